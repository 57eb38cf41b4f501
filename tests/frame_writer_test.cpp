// The writer thread: jobs run in order, at most `depth` wait, the first failure comes back to
// the step loop and no job after it runs (no frame is written after a failed one).
#include <catch2/catch.hpp>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "io/frame_writer.h"

using namespace mmsim;

TEST_CASE("the writer thread runs jobs in order and holds at most depth of them", "[io][writer]") {
    // No sleeps: job k waits until the test opens its gate, and the test opens it only once the
    // producer's submits have returned as far as the depth allows. What each job sees when it
    // ends is then fixed by the writer's bound alone.
    const int depth = 2, jobs = 6;
    std::mutex m;
    std::condition_variable changed;
    int opened = 0, returned = 0;
    std::vector<int> done, returnedAtEnd;
    {
        FrameWriter writer(depth);
        std::thread producer([&] {
            for (int k = 0; k < jobs; ++k) {
                writer.submit([&, k] {
                    std::unique_lock<std::mutex> lock(m);
                    changed.wait(lock, [&] { return opened > k; });
                    done.push_back(k);
                    returnedAtEnd.push_back(returned);
                });
                std::lock_guard<std::mutex> lock(m);
                ++returned;
                changed.notify_all();
            }
        });
        for (int k = 0; k < jobs; ++k) {
            std::unique_lock<std::mutex> lock(m);
            changed.wait(lock, [&] { return returned >= std::min(k + depth, jobs); });
            ++opened;
            changed.notify_all();
        }
        producer.join();
        writer.finish();
    }
    CHECK(done == std::vector<int>{0, 1, 2, 3, 4, 5});
    // While job k runs, job k + 1 waits and submit k + 2 must not have returned: at most depth
    // jobs queued or running. An unbounded queue lets the producer run ahead.
    for (int k = 0; k < jobs; ++k) {
        INFO("job " << k);
        CHECK(returnedAtEnd[std::size_t(k)] == std::min(k + depth, jobs));
    }
}

TEST_CASE("a failed write stops every later one and reaches the step loop", "[io][writer]") {
    FrameWriter writer(2);
    std::vector<int> done;
    writer.submit([&] { done.push_back(0); });
    writer.submit([&] { throw std::runtime_error("disk full"); });
    bool thrown = false;
    try {
        for (int k = 2; k < 8; ++k) writer.submit([&, k] { done.push_back(k); });
        writer.finish();
    } catch (const std::runtime_error& e) {
        thrown = std::string(e.what()) == "disk full";
    }
    CHECK(thrown);
    CHECK_THROWS_AS(writer.finish(), std::runtime_error);
    // Jobs queued before the failure was seen are dropped, never run after it.
    CHECK(done == std::vector<int>{0});
}
