// JSON lines for kobuki-dump (see feedback_json.hpp).
#include "tools/lib/feedback_json.hpp"

#include <cstdarg>
#include <cstdio>

namespace commap::tools {

using namespace commap::hal::kobuki;
namespace {

// Appends printf-style text; `ok` turns false once the buffer is exhausted.
struct Writer {
  std::span<char> out;
  std::size_t n = 0;
  bool ok = true;
  __attribute__((format(printf, 2, 3))) void put(const char* fmt, ...) {
    if (!ok) return;
    va_list ap;
    va_start(ap, fmt);
    const int w = std::vsnprintf(out.data() + n, out.size() - n, fmt, ap);
    va_end(ap);
    if (w < 0 || static_cast<std::size_t>(w) >= out.size() - n) { ok = false; return; }
    n += static_cast<std::size_t>(w);
  }
  std::size_t done() const { return ok ? n : 0; }
};

void put_version(Writer& w, const Version& v) {
  w.put(",\"version\":%u,\"major\":%u,\"minor\":%u,\"patch\":%u,\"slen\":%u}", v.raw, v.major, v.minor, v.patch,
        v.slen);
}

}  // namespace

std::size_t format_feedback_json(std::uint8_t id, const Feedback& fb, std::uint64_t frame, std::span<char> out) {
  if (out.empty()) return 0;
  Writer w{out};
  w.put("{\"id\":%u,\"frame\":%llu", id, static_cast<unsigned long long>(frame));
  switch (id) {
    case kFbBasicSensorData: {
      const BasicSensorData& b = fb.basic;
      w.put(",\"timestamp_ms\":%u,\"bumper\":%u,\"wheel_drop\":%u,\"cliff\":%u,\"left_encoder\":%u,"
            "\"right_encoder\":%u,\"left_pwm\":%d,\"right_pwm\":%d,\"buttons\":%u,\"charger\":%u,"
            "\"battery\":%u,\"overcurrent\":%u}",
            b.timestamp_ms, b.bumper, b.wheel_drop, b.cliff, b.left_encoder, b.right_encoder, b.left_pwm, b.right_pwm,
            b.buttons, b.charger, b.battery, b.overcurrent);
      break;
    }
    case kFbDockingIr:
      w.put(",\"right\":%u,\"central\":%u,\"left\":%u}", fb.dock_ir.right, fb.dock_ir.central, fb.dock_ir.left);
      break;
    case kFbInertialSensor:
      w.put(",\"heading\":%d,\"heading_rate\":%d}", fb.inertial.heading, fb.inertial.heading_rate);
      break;
    case kFbCliff:
      w.put(",\"right\":%u,\"centre\":%u,\"left\":%u}", fb.cliff.right, fb.cliff.centre, fb.cliff.left);
      break;
    case kFbCurrent:
      w.put(",\"left\":%u,\"right\":%u}", fb.current.left, fb.current.right);
      break;
    case kFbHardwareVersion: put_version(w, fb.hardware); break;
    case kFbFirmwareVersion: put_version(w, fb.firmware); break;
    case kFbRawGyro: {
      const RawGyro& g = fb.gyro;
      w.put(",\"frame_id\":%u,\"count\":%u,\"samples\":[", g.frame_id, g.count);
      for (std::size_t i = 0; i < g.samples && i < kMaxGyroSamples; ++i) {
        w.put("%s{\"x\":%d,\"y\":%d,\"z\":%d}", i == 0 ? "" : ",", g.sample[i].x, g.sample[i].y, g.sample[i].z);
      }
      w.put("]}");
      break;
    }
    case kFbGeneralPurposeInput: {
      const GeneralPurposeInput& g = fb.gpi;
      w.put(",\"digital_in\":%u,\"analog_in\":[%u,%u,%u,%u]}", g.digital, g.analog[0], g.analog[1], g.analog[2],
            g.analog[3]);
      break;
    }
    case kFbUdid:
      w.put(",\"udid0\":%u,\"udid1\":%u,\"udid2\":%u}", fb.udid.udid0, fb.udid.udid1, fb.udid.udid2);
      break;
    case kFbControllerInfo:
      w.put(",\"type\":%u,\"p\":%u,\"i\":%u,\"d\":%u}", fb.controller.type, fb.controller.p, fb.controller.i,
            fb.controller.d);
      break;
    default:
      return 0;
  }
  return w.done();
}

std::size_t format_summary_json(const FinderCounters& f, const DumpCounters& d, std::span<char> out) {
  if (out.empty()) return 0;
  Writer w{out};
  w.put("{\"summary\":true,\"bytes\":%llu,\"frames\":%llu,\"checksum_errors\":%llu,\"malformed_frames\":%llu,"
        "\"truncated_frames\":%llu,\"skipped_bytes\":%llu,\"subpayloads\":%llu,\"malformed_subpayloads\":%llu,"
        "\"unknown_subpayloads\":%llu}",
        static_cast<unsigned long long>(f.bytes_in), static_cast<unsigned long long>(f.frames_ok),
        static_cast<unsigned long long>(f.checksum_errors), static_cast<unsigned long long>(f.malformed_frames),
        static_cast<unsigned long long>(f.truncated_frames), static_cast<unsigned long long>(f.skipped_bytes),
        static_cast<unsigned long long>(d.subpayloads), static_cast<unsigned long long>(d.malformed_subpayloads),
        static_cast<unsigned long long>(d.unknown_subpayloads));
  return w.done();
}

}  // namespace commap::tools
