#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <cstdlib>

#include "solver/backend.h"

// MMSIM_THREADS=N caps the CPU backend at N threads in this test process (unset or 0: all
// cores), so that `ctest -j` can give each test its share of the cores instead.
int main(int argc, char* argv[]) {
    if (const char* threads = std::getenv("MMSIM_THREADS")) mmsim::setCpuThreads(std::atoi(threads));
    return Catch::Session().run(argc, argv);
}
