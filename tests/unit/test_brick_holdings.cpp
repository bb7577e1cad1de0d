// The master's belief of where bricks live, indexed by slave and by brick:
// the two indexes must agree through every change.
#include <doctest/doctest.h>

#include "master/brick_holdings.h"

using vrc::master::BrickHoldings;
using Set = std::set<vrc::proto::SlaveId>;

TEST_CASE("brick holdings: added, removed, replaced by a report, forgotten with a slave") {
  BrickHoldings h;
  constexpr std::uint64_t kA = 1, kB = 2;
  h.add(kA, 1, 10);
  h.add(kA, 2, 10);
  h.add(kA, 2, 11);
  h.add(kB, 1, 10);
  CHECK(h.holders(kA, 10) == Set{1, 2});
  CHECK(h.holders(kB, 10) == Set{1});
  CHECK(h.holders(kA, 12).empty());
  CHECK(h.holders(7, 10).empty());
  CHECK(h.bricks_held(kA) == 2);
  CHECK(h.held_by(1) == 2);  // one of each dataset
  h.remove(kA, 2, 10);
  CHECK(h.holders(kA, 10) == Set{1});
  CHECK(h.holders(kA, 10).count(2) == 0);
  CHECK(h.holders(kA, 11).count(2) == 1);
  h.remove(kA, 3, 10);  // nobody's: no change
  CHECK(h.holders(kA, 10) == Set{1});
  // A frame's report replaces what was believed of that slave, in both indexes.
  h.replace(kA, 2, {12, 13});
  CHECK(h.holders(kA, 11).empty());
  CHECK(h.holders(kA, 12) == Set{2});
  CHECK(h.bricks_held(kA) == 3);  // 10, 12, 13
  h.forget(1);
  CHECK(h.holders(kA, 10).empty());
  CHECK(h.holders(kB, 10).empty());
  CHECK(h.held_by(1) == 0);
  CHECK(h.bricks_held(kA) == 2);
  CHECK(h.held_by(2) == 2);
}

TEST_CASE("a report replaces a slave's holdings brick by brick: kept, dropped and new, in any order, repeats once") {
  BrickHoldings h;
  constexpr std::uint64_t kA = 1;
  h.replace(kA, 1, {5, 3, 9, 3});
  h.replace(kA, 2, {3, 4});
  CHECK(h.held_by(1) == 3);
  h.replace(kA, 1, {9, 1, 4, 12});  // 3 and 5 go, 9 stays, 1, 4 and 12 come
  CHECK(h.held_by(1) == 4);
  CHECK(h.holders(kA, 3) == Set{2});
  CHECK(h.holders(kA, 5).empty());
  CHECK(h.holders(kA, 9) == Set{1});
  CHECK(h.holders(kA, 1) == Set{1});
  CHECK(h.holders(kA, 4) == Set{1, 2});
  CHECK(h.holders(kA, 12) == Set{1});
  CHECK(h.bricks_held(kA) == 5);  // 1, 3, 4, 9, 12
  h.replace(kA, 1, {});
  CHECK(h.held_by(1) == 0);
  CHECK(h.holders(kA, 4) == Set{2});
  CHECK(h.bricks_held(kA) == 2);
}
