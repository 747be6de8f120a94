// The build links the double-precision Bullet.
#include <catch2/catch.hpp>

#include "collision/collision_world.h"

TEST_CASE("the linked Bullet is the double-precision build", "[build]") {
  REQUIRE(facet::CollisionWorld::scalarBytes() == 8);
}
