// Counts heap allocations, to test that a hot path (OrcaSimulator::step, World::step) does
// not allocate. alloc_counter.cpp replaces the global operator new and delete once for the
// whole arena_tests binary; include this header and compare counts around the call:
//
//   const std::size_t before = uavarena::test::thread_allocation_count();
//   simulator.step(dt);
//   EXPECT_EQ(uavarena::test::thread_allocation_count(), before);
//
// Do not define another global operator new in this binary.
#pragma once

#include <cstddef>

namespace uavarena::test {

// Calls of any global operator new (every form, every thread) since the program started.
std::size_t allocation_count();

// Calls of any global operator new made by the calling thread since it started.
std::size_t thread_allocation_count();

}  // namespace uavarena::test
