// Simulated radio medium: link model, loss and delay draws, fixed receive queues.
#include "hal/fake/radio_medium.hpp"

#include <cstring>

namespace commap::hal::fake {

RadioMedium::RadioMedium(int robots, const LinkModel& links, const Clock& clock,
                         const MediumConfig& config)
    : robots_(robots > 0 ? robots : 0),
      links_(links),
      clock_(clock),
      config_(config),
      capacity_(config.queue_capacity > 0 ? config.queue_capacity : 1),
      rng_(config.seed) {
  if (config_.delay_max < config_.delay_min) config_.delay_max = config_.delay_min;
  radios_.reserve(static_cast<std::size_t>(robots_));
  for (int i = 0; i < robots_; ++i) radios_.emplace_back(this, i);
  slots_.resize(static_cast<std::size_t>(robots_) * capacity_);
  heard_.resize(static_cast<std::size_t>(robots_) * static_cast<std::size_t>(robots_));
  queue_full_.assign(static_cast<std::size_t>(robots_), 0);
}

double RadioMedium::uniform() { return rng_.uniform(); }

SendResult RadioMedium::FakeRadio::send(std::span<const std::uint8_t> payload) {
  return medium_->transmit(*this, payload);
}

bool RadioMedium::FakeRadio::receive(ReceivedDatagram& out) { return medium_->deliver(*this, out); }

SendResult RadioMedium::transmit(FakeRadio& from, std::span<const std::uint8_t> payload) {
  if (payload.size() > kMaxRadioPayload) {
    ++from.counters_.too_large;
    return SendResult::kTooLarge;
  }
  ++from.counters_.sent;
  ++counters_.transmissions;
  const Nanos now = clock_.now();
  for (int to = 0; to < robots_; ++to) {
    if (to == from.id_) continue;
    const std::optional<double> signal = links_.signal_dbm(from.id_, to);
    if (!signal) {
      ++counters_.no_link;
      continue;
    }
    // Draw loss and delay for every reachable receiver, so the draws of one pair do not depend
    // on whether another pair's queue happened to be full.
    const bool lost = uniform() < config_.loss;
    const Nanos span = config_.delay_max - config_.delay_min;
    const Nanos delay = config_.delay_min +
                        (span > 0 ? static_cast<Nanos>(uniform() * static_cast<double>(span + 1)) : 0);
    if (lost) {
      ++counters_.lost;
      continue;
    }
    Slot* q = queue_of(to);
    Slot* free_slot = nullptr;
    for (std::size_t i = 0; i < capacity_ && !free_slot; ++i)
      if (!q[i].used) free_slot = &q[i];
    if (!free_slot) {
      ++counters_.queue_full;
      ++queue_full_[static_cast<std::size_t>(to)];
      ++radios_[static_cast<std::size_t>(to)].counters_.queue_full;  // as the kernel's SO_RXQ_OVFL
      continue;
    }
    free_slot->used = true;
    free_slot->settled = false;
    free_slot->from = from.id_;
    free_slot->signal_dbm = *signal;
    free_slot->arrive_at = now + delay;
    free_slot->order = order_++;
    free_slot->size = payload.size();
    if (!payload.empty()) std::memcpy(free_slot->data, payload.data(), payload.size());
    ++counters_.queued;
  }
  return SendResult::kSent;
}

void RadioMedium::settle(int to) {
  if (to < 0 || to >= robots_) return;
  const Nanos now = clock_.now();
  Slot* q = queue_of(to);
  for (std::size_t i = 0; i < capacity_; ++i) {
    Slot& s = q[i];
    if (!s.used || s.settled || s.arrive_at > now) continue;
    s.settled = true;
    Heard& h = heard_[static_cast<std::size_t>(to * robots_ + s.from)];
    if (!h.valid || s.arrive_at >= h.at) h = Heard{true, s.signal_dbm, s.arrive_at};
  }
}

bool RadioMedium::deliver(FakeRadio& to, ReceivedDatagram& out) {
  settle(to.id_);
  const Nanos now = clock_.now();
  Slot* q = queue_of(to.id_);
  Slot* best = nullptr;
  for (std::size_t i = 0; i < capacity_; ++i) {
    Slot& s = q[i];
    if (!s.used || s.arrive_at > now) continue;
    if (!best || s.arrive_at < best->arrive_at ||
        (s.arrive_at == best->arrive_at && s.order < best->order))
      best = &s;
  }
  if (!best) return false;
  out.sender_id = best->from;
  out.signal_dbm = best->signal_dbm;
  out.stamp = best->arrive_at;
  out.size = best->size;
  if (best->size > 0) std::memcpy(out.data.data(), best->data, best->size);
  best->used = false;
  ++to.counters_.received;
  return true;
}

}  // namespace commap::hal::fake
