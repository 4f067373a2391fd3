// The Kobuki protocol's byte order: every multi-byte field on the wire is little-endian, read
// and written through the project's one codec (common/le_bytes.hpp).
#pragma once

#include "common/le_bytes.hpp"

namespace commap::hal::kobuki {

using le::get_i16;
using le::get_u16;
using le::get_u32;
using le::put_i16;
using le::put_u16;
using le::put_u32;

}  // namespace commap::hal::kobuki
