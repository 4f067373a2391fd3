// The loop thread's real-time settings: granted with the privilege (root here, when the tests
// run as root), refused without it naming the call, the reason and what grants it.
#include "hal/linux/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <string>
#include <thread>

#include "tests/support/sanitizers.hpp"

namespace commap::hal {
namespace {

TEST(RealtimeLinux, APriorityOutsideTheRangeIsRefused) {
  for (int p : {0, 100, -3}) {
    const Status s = set_fifo_priority(p);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.error().message.find("outside 1..99"), std::string::npos) << s.error().message;
  }
}

TEST(RealtimeLinux, GrantedWithThePrivilege) {
  if (::geteuid() != 0) GTEST_SKIP() << "not root: the privileged path cannot be tried";
  // On a thread of its own, so the test runner's threads keep their scheduler.
  int policy = -1, priority = -1;
  std::string error;
  std::thread t([&] {
    const Status s = set_fifo_priority(7);
    if (!s.ok()) error = s.error().message;
    sched_param p{};
    (void)::pthread_getschedparam(::pthread_self(), &policy, &p);
    priority = p.sched_priority;
  });
  t.join();
  EXPECT_EQ(error, "");
  EXPECT_EQ(policy, SCHED_FIFO);
  EXPECT_EQ(priority, 7);
  const Status m = lock_memory();
  EXPECT_TRUE(m.ok()) << m.error().message;
  ::munlockall();
}

// A thread beside the loop lowers itself, with no privilege: SCHED_BATCH at nice 10, that thread
// only (the caller's other threads keep theirs).
TEST(RealtimeLinux, AThreadBesideTheLoopLowersItself) {
  int policy = -1, nice = -100;
  std::string error;
  std::thread t([&] {
    const Status s = lower_this_thread(10);
    if (!s.ok()) error = s.error().message;
    sched_param p{};
    (void)::pthread_getschedparam(::pthread_self(), &policy, &p);
    errno = 0;
    nice = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)));
  });
  t.join();
  EXPECT_EQ(error, "");
  EXPECT_EQ(policy, SCHED_BATCH);
  EXPECT_EQ(nice, 10);
  int mine = -1;
  sched_param p{};
  (void)::pthread_getschedparam(::pthread_self(), &mine, &p);
  EXPECT_EQ(mine, SCHED_OTHER);
}

// In a child without the privilege: as root, a child that became nobody; otherwise this user,
// with its memlock limit brought down to a page.
TEST(RealtimeLinux, RefusedWithoutThePrivilegeNamingWhatGrantsIt) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    const rlimit one_page{4096, 4096};
    (void)::setrlimit(RLIMIT_MEMLOCK, &one_page);
    const rlimit no_rt{0, 0};
    (void)::setrlimit(RLIMIT_RTPRIO, &no_rt);
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);
    std::string out = set_fifo_priority(10).error().message + "\n";
    const Status m = lock_memory();
    out += m.ok() ? std::string("locked") : m.error().message;
    (void)!::write(fds[1], out.data(), out.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string text;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_NE(text.find("SCHED_FIFO priority 10: Operation not permitted (needs CAP_SYS_NICE"), std::string::npos) << text;
  if (test::kMlockallIsIntercepted) {
    EXPECT_NE(text.find("locked"), std::string::npos) << text;
  } else {
    EXPECT_NE(text.find("mlockall: "), std::string::npos) << text;
    EXPECT_NE(text.find("(needs CAP_IPC_LOCK"), std::string::npos) << text;
  }
}

}  // namespace
}  // namespace commap::hal
