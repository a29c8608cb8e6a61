// The real-time setup's report (coop/platform/posix/periodic_clock.hpp): what was asked, granted and refused.
#include <CppUTest/TestHarness.h>

#include <cerrno>
#include <cstring>
#include <pthread.h>
#include <sched.h>
#include <string>
#include <thread>

#include "coop/platform/posix/periodic_clock.hpp"

using namespace coop::posix;

TEST_GROUP(RealTimeSetup){};

TEST(RealTimeSetup, ACpuThatExistsIsPinnedAndOneThatDoesNotIsRefusedWithItsReason) {
  // in a thread of its own, so that the test process keeps its scheduling
  std::thread t([] {
    RealTimeRequest ask;
    ask.fifo_priority = 0;  // not asked
    ask.lock_memory = false;
    cpu_set_t allowed;
    CHECK(pthread_getaffinity_np(pthread_self(), sizeof allowed, &allowed) == 0);
    int cpu = 0;
    while (cpu < CPU_SETSIZE && !CPU_ISSET(cpu, &allowed)) ++cpu;
    ask.cpu = cpu;
    RealTimeSetup got = enter_real_time(ask);
    CHECK(got.cpu_pinned);
    CHECK(got.complete(ask));
    CHECK_EQUAL(cpu, sched_getcpu());
    char text[256];
    describe(ask, got, text, sizeof text);
    CHECK(std::string(text).find("pinned") != std::string::npos);
    CHECK(std::string(text).find("scheduler: not asked") != std::string::npos);

    ask.cpu = CPU_SETSIZE + 5;
    got = enter_real_time(ask);
    CHECK_FALSE(got.cpu_pinned);
    CHECK_EQUAL(EINVAL, got.cpu_error);
    CHECK_FALSE(got.complete(ask));
    describe(ask, got, text, sizeof text);
    CHECK(std::string(text).find(std::strerror(EINVAL)) != std::string::npos);
  });
  t.join();
}

TEST(RealTimeSetup, WhatTheSystemRefusesIsReportedAndTheLineIsAlwaysTerminated) {
  std::thread t([] {
    RealTimeRequest ask;
    ask.fifo_priority = 10;
    ask.lock_memory = false;
    const RealTimeSetup got = enter_real_time(ask);
    // either granted (root, rtprio) or refused with the reason: never both, never silent
    CHECK(got.sched_fifo != (got.fifo_error != 0));
    CHECK(got.complete(ask) == got.sched_fifo);
    char text[256];
    describe(ask, got, text, sizeof text);
    const std::string line(text);
    CHECK(line.find(got.sched_fifo ? "SCHED_FIFO 10: granted" : "SCHED_FIFO 10: refused") != std::string::npos);
    char tiny[8];
    const std::size_t n = describe(ask, got, tiny, sizeof tiny);
    CHECK_EQUAL(7u, n);
    CHECK_EQUAL('\0', tiny[7]);
  });
  t.join();
}
