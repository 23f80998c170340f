// Worlds for the arena tests that place agents by hand.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>

#include "arena/world.h"

namespace uavarena::test_support {

// A world of `config`, reset with `seed`. A config that does not validate fails the test.
inline World reset_world(const ScenarioConfig& config, uint64_t seed) {
  const auto invalid = validate(config);
  EXPECT_FALSE(invalid.has_value()) << *invalid;
  World world(config);
  world.reset(seed);
  return world;
}

}  // namespace uavarena::test_support
