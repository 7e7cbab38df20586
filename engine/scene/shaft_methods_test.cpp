#include "engine/scene/shaft_methods.h"

#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>
#include <utility>

#include "engine/scene/frame_spec.h"

namespace shafts {
namespace {

// Every method has exactly one row and one name, so no question about a
// method falls through to the exception and `--method` reads back what it
// wrote (a new enum value without a row fails here).
TEST(ShaftMethodTraits, EveryMethodHasOneRowAndItsNameParsesBack) {
  std::set<ShaftMethod> rows;
  std::set<std::string> names;
  for (const ShaftMethodTraits& t : kShaftMethodTraits) {
    EXPECT_TRUE(rows.insert(t.method).second) << t.name << " has two rows";
    EXPECT_TRUE(names.insert(t.name).second) << t.name << " names two rows";
    EXPECT_EQ(parse_shaft_method(t.name), t.method) << t.name;
  }
  EXPECT_EQ(rows.size(), size_t(ShaftMethod::Epipolar) + 1) << "an enum value without a row";
  for (size_t i = 0; i < kShaftMethods.size(); ++i)
    EXPECT_EQ(kShaftMethods[i], kShaftMethodTraits[i].method) << i;
  EXPECT_EQ(parse_shaft_method("Subtract"), std::nullopt);
}

// The columns agree with each other: what only slices can have, only slice
// methods have, and exactly `none` adds no passes.
TEST(ShaftMethodTraits, ColumnsAgree) {
  for (const ShaftMethodTraits& t : kShaftMethodTraits) {
    if (!t.slices) {
      EXPECT_FALSE(t.whole_view_volume || t.reduced_scale || t.slab_offsets || t.cull_mask)
          << t.name;
      EXPECT_TRUE(t.passes != ShaftPasses::ShieldedSum && t.passes != ShaftPasses::InPlace &&
                  t.passes != ShaftPasses::FullVolume)
          << t.name;
    }
    // A reduced scale and slab offsets need a shielded sum of their own.
    if (t.reduced_scale || t.slab_offsets) {
      EXPECT_EQ(t.passes, ShaftPasses::ShieldedSum) << t.name;
    }
    EXPECT_EQ(t.passes == ShaftPasses::None, t.method == ShaftMethod::None) << t.name;
    EXPECT_EQ(t.count == ShaftCount::None, t.method == ShaftMethod::None) << t.name;
    // A slice method is drawn at a slice count, and only a slice method is.
    EXPECT_EQ(t.count == ShaftCount::Slices, t.slices) << t.name;
  }
}

// Each count names its own field of the frame, so setting one method's count
// leaves the others' as they were.
TEST(ShaftMethodTraits, EachCountIsItsOwnField) {
  for (ShaftMethod m : kShaftMethods) {
    FrameSpec s;
    const FrameSpec before = s;
    uint32_t* n = shaft_count(s, m);
    ASSERT_EQ(n == nullptr, m == ShaftMethod::None) << shaft_method_name(m);
    if (!n) continue;
    *n += 7;
    EXPECT_EQ(*n, shaft_count(before, m) + 7) << shaft_method_name(m);
    for (ShaftMethod other : kShaftMethods) {
      if (other != m && shaft_method_traits(other).count != shaft_method_traits(m).count) {
        EXPECT_EQ(shaft_count(std::as_const(s), other), shaft_count(before, other))
            << shaft_method_name(m);
      }
    }
  }
}

// What a row says is what the settings check enforces: a shaft scale below 1
// is accepted exactly for the methods whose row takes it.
TEST(ShaftMethodTraits, ReducedScaleIsAcceptedWhereTheRowSaysSo) {
  auto scene = std::make_shared<Scene>();
  scene->terrain.emplace();  // an occluder: the frame has shafts
  FrameSpec s;
  s.scene = scene;
  s.shaft_scale = 0.5;
  for (ShaftMethod m : kShaftMethods) {
    s.shaft_method = m;
    if (m == ShaftMethod::None) continue;  // no shafts pass to scale
    ASSERT_TRUE(s.has_shafts()) << shaft_method_name(m);
    EXPECT_EQ(shaft_scale_problem(s).empty(), shaft_method_traits(m).reduced_scale)
        << shaft_method_name(m);
  }
  s.shaft_method = ShaftMethod::RayMarch;
  EXPECT_EQ(shaft_scale_problem(s),
            "a shaft scale below 1 is for the subtract and subtract32 methods only, not raymarch");
}

}  // namespace
}  // namespace shafts
