// The systemd notification protocol by hand (sd_notify(3)): datagrams to the unix socket named by
// $NOTIFY_SOCKET, so the unit can be Type=notify with a watchdog (WatchdogSec=) without linking
// libsystemd. Opened at start; keepalive() is what the control loop calls every period.
#pragma once

#include <cstddef>

#include "hal/clock.hpp"

namespace commap::hal {

class SystemdNotifier {
 public:
  // Reads $NOTIFY_SOCKET (a path, or @name for the abstract namespace) and $WATCHDOG_USEC (with
  // $WATCHDOG_PID, when set, naming this process). Without them every call does nothing: the
  // program runs as well outside systemd.
  SystemdNotifier();
  ~SystemdNotifier();
  SystemdNotifier(const SystemdNotifier&) = delete;
  SystemdNotifier& operator=(const SystemdNotifier&) = delete;

  bool active() const { return fd_ >= 0; }
  // The watchdog period systemd asked for (0: no watchdog).
  Nanos watchdog_period() const { return watchdog_; }

  // "READY=1": start-up is over (the unit's watchdog runs from here).
  void ready() { send("READY=1"); }
  // "STOPPING=1": the clean stop has begun.
  void stopping() { send("STOPPING=1"); }
  // "WATCHDOG=1" when a quarter of the watchdog period has passed since the last one: the loop
  // calls it every period and so proves it still runs. No allocation, one sendto() at most.
  void keepalive(Nanos now);

  std::size_t sent() const { return sent_; }
  std::size_t failed() const { return failed_; }

 private:
  void send(const char* text);

  int fd_ = -1;
  Nanos watchdog_ = 0;
  Nanos last_ping_ = -1;
  std::size_t sent_ = 0;
  std::size_t failed_ = 0;
};

}  // namespace commap::hal
