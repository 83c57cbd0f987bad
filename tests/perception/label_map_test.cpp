#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/base/options.hpp>
#include <vantage/perception/label_map.hpp>

namespace vantage::perception {
namespace {

// Voxels (first .. first + count - 1, 0, 0).
std::vector<VoxelKey> row(int first, int count) {
  std::vector<VoxelKey> keys;
  for (int i = 0; i < count; ++i) keys.push_back({first + i, 0, 0});
  return keys;
}

std::vector<VoxelKey> join(std::vector<VoxelKey> a, const std::vector<VoxelKey>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Round numbers that stay exact in float: no threshold sits on a rounding boundary.
FusionOptions test_options() {
  FusionOptions o;
  o.initial_confidence = 0.5;
  o.confidence_increment = 0.25;
  o.confidence_decrement = 0.25;
  o.deletion_threshold = 0.125;
  o.max_confidence = 1.0;
  return o;
}

LabelMap make_map(const FusionOptions& o = test_options()) {
  auto map = LabelMap::create(o);
  EXPECT_TRUE(map.has_value());
  return std::move(*map);
}

TEST(LabelMapTest, FirstProposalGetsANewLabelWithInitialConfidence) {
  LabelMap map = make_map();
  const auto r = map.integrate_voxels(1, "chair", 0.8, row(0, 100));
  EXPECT_EQ(r.rule, FusionRule::kNewLabel);
  EXPECT_EQ(r.voxels, 100u);
  EXPECT_EQ(r.labelled_voxels, 0u);
  ASSERT_NE(map.find({42, 0, 0}), nullptr);
  EXPECT_FLOAT_EQ(map.find({42, 0, 0})->confidence(r.label), 0.5f);
  const LabelInfo* info = map.label(r.label);
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->voxels, 100u);
  EXPECT_EQ(info->views, (std::set<std::int64_t>{1}));
  EXPECT_DOUBLE_EQ(info->class_scores.at("chair"), 0.8);
}

TEST(LabelMapTest, LessThanFivePercentLabelledGivesANewLabel) {
  LabelMap map = make_map();
  const auto a = map.integrate_voxels(1, "chair", 1.0, row(0, 100));
  // 4 of 100 voxels (4%) are labelled.
  const auto b = map.integrate_voxels(2, "chair", 1.0, row(96, 100));
  EXPECT_EQ(b.rule, FusionRule::kNewLabel);
  EXPECT_EQ(b.labelled_voxels, 4u);
  EXPECT_NE(b.label, a.label);
  EXPECT_EQ(map.labels().size(), 2u);
  // The shared voxels carry both labels, the old one untouched.
  const VoxelLabels* shared = map.find({97, 0, 0});
  ASSERT_NE(shared, nullptr);
  EXPECT_FLOAT_EQ(shared->confidence(a.label), 0.5f);
  EXPECT_FLOAT_EQ(shared->confidence(b.label), 0.5f);
}

TEST(LabelMapTest, FivePercentLabelledIsAbsorbed) {
  LabelMap map = make_map();
  const auto a = map.integrate_voxels(1, "chair", 1.0, row(0, 100));
  const auto b = map.integrate_voxels(2, "chair", 1.0, row(95, 100));  // 5 of 100
  EXPECT_EQ(b.rule, FusionRule::kAbsorbed);
  EXPECT_EQ(b.label, a.label);
  EXPECT_EQ(map.labels().size(), 1u);
  EXPECT_EQ(map.label(a.label)->voxels, 195u);
  EXPECT_EQ(map.label(a.label)->views, (std::set<std::int64_t>{1, 2}));
}

TEST(LabelMapTest, MostFrequentLabelAbsorbsTheProposal) {
  LabelMap map = make_map();
  const auto a = map.integrate_voxels(1, "chair", 1.0, row(0, 100));
  const auto b = map.integrate_voxels(2, "tv", 1.0, row(200, 100));
  // 30 voxels of A, 10 of B, 60 new.
  const auto c =
      map.integrate_voxels(3, "chair", 1.0, join(join(row(70, 30), row(200, 10)), row(400, 60)));
  EXPECT_EQ(c.rule, FusionRule::kAbsorbed);
  EXPECT_EQ(c.label, a.label);
  EXPECT_EQ(c.labelled_voxels, 40u);
  // Voxels that had A gain the increment, every other voxel of the proposal gets A initially.
  EXPECT_FLOAT_EQ(map.find({75, 0, 0})->confidence(a.label), 0.75f);
  EXPECT_FLOAT_EQ(map.find({205, 0, 0})->confidence(a.label), 0.5f);
  EXPECT_FLOAT_EQ(map.find({450, 0, 0})->confidence(a.label), 0.5f);
  // Outside the proposal nothing changes.
  EXPECT_FLOAT_EQ(map.find({10, 0, 0})->confidence(a.label), 0.5f);
  EXPECT_FLOAT_EQ(map.find({250, 0, 0})->confidence(b.label), 0.5f);
  EXPECT_EQ(map.label(a.label)->voxels, 100u + 70u);
}

TEST(LabelMapTest, OtherLabelsInTheProposalLoseConfidence) {
  LabelMap map = make_map();
  const auto a = map.integrate_voxels(1, "chair", 1.0, row(0, 100));
  const auto b = map.integrate_voxels(2, "tv", 1.0, row(200, 100));
  const auto proposal = join(row(70, 30), row(200, 10));
  map.integrate_voxels(3, "chair", 1.0, proposal);
  EXPECT_FLOAT_EQ(map.find({205, 0, 0})->confidence(b.label), 0.25f);
  EXPECT_FLOAT_EQ(map.find({250, 0, 0})->confidence(b.label), 0.5f);
  EXPECT_FLOAT_EQ(map.find({75, 0, 0})->confidence(a.label), 0.75f);
}

TEST(LabelMapTest, LabelsBelowTheThresholdAreDeletedFromTheVoxel) {
  LabelMap map = make_map();
  const auto a = map.integrate_voxels(1, "chair", 1.0, row(0, 100));
  const auto b = map.integrate_voxels(2, "tv", 1.0, row(200, 100));
  const auto proposal = join(row(70, 30), row(200, 10));
  map.integrate_voxels(3, "chair", 1.0, proposal);                 // B: 0.5 -> 0.25
  const auto r = map.integrate_voxels(4, "chair", 1.0, proposal);  // B: 0.25 -> 0 < 0.125
  EXPECT_EQ(r.label, a.label);
  EXPECT_EQ(r.entries_deleted, 10u);
  EXPECT_TRUE(r.labels_deleted.empty());
  EXPECT_FLOAT_EQ(map.find({205, 0, 0})->confidence(b.label), 0.0f);
  EXPECT_EQ(map.find({205, 0, 0})->size(), 1u);
  EXPECT_EQ(map.label(b.label)->voxels, 90u);
  // Repeated support saturates at max_confidence.
  map.integrate_voxels(5, "chair", 1.0, proposal);
  EXPECT_FLOAT_EQ(map.find({75, 0, 0})->confidence(a.label), 1.0f);
}

TEST(LabelMapTest, ALabelLeftInNoVoxelIsDeleted) {
  LabelMap map = make_map();
  const auto a = map.integrate_voxels(1, "chair", 1.0, row(0, 100));
  const auto b = map.integrate_voxels(2, "tv", 1.0, row(0, 100));  // absorbed by A: same voxels
  ASSERT_EQ(b.label, a.label);
  // A small label elsewhere, then proposals that A wins cover all of it.
  const auto small = map.integrate_voxels(3, "cup", 1.0, row(300, 5));
  ASSERT_EQ(small.rule, FusionRule::kNewLabel);
  const auto proposal = join(row(0, 95), row(300, 5));
  map.integrate_voxels(4, "chair", 1.0, proposal);                 // cup 0.5 -> 0.25
  const auto r = map.integrate_voxels(5, "chair", 1.0, proposal);  // cup deleted everywhere
  EXPECT_EQ(r.labels_deleted, (std::vector<LabelId>{small.label}));
  EXPECT_EQ(map.label(small.label), nullptr);
  EXPECT_EQ(map.labels().size(), 1u);
}

TEST(LabelMapTest, TooSmallProposalsAreRejected) {
  LabelMap map = make_map();
  const auto r = map.integrate_voxels(1, "chair", 1.0, row(0, 2));
  EXPECT_EQ(r.rule, FusionRule::kRejected);
  EXPECT_TRUE(map.voxels().empty());
  EXPECT_TRUE(map.labels().empty());
}

TEST(LabelMapTest, PointsFallInVoxelsOfTheConfiguredSize) {
  LabelMap map = make_map();
  Proposal p;
  p.view_id = 3;
  p.class_name = "bottle";
  // 0.05 m voxels: these 4 points fall in 3 voxels; the NaN point is ignored.
  p.points = {{0.01, 0.01, 0.01},
              {0.04, 0.02, 0.03},
              {0.06, 0.0, 0.0},
              {-0.01, 0.0, 0.0},
              {std::nan(""), 0.0, 0.0}};
  const auto r = map.integrate(p);
  EXPECT_EQ(r.voxels, 3u);
  EXPECT_NE(map.find({0, 0, 0}), nullptr);
  EXPECT_NE(map.find({1, 0, 0}), nullptr);
  EXPECT_NE(map.find({-1, 0, 0}), nullptr);
  EXPECT_TRUE(map.center_of({1, 2, 3}).isApprox(Eigen::Vector3d(0.075, 0.125, 0.175)));
}

TEST(LabelMapTest, ObservedColumnsAreThoseOfDepthPointsInTheHeightBand) {
  LabelMap map = make_map();
  const std::vector<Eigen::Vector3d> points = {{0.12, 0.31, 0.0}, {1.0, 1.0, 2.5}};
  map.observe(points);
  EXPECT_TRUE(map.column_observed(2, 6));
  EXPECT_FALSE(map.column_observed(20, 20));  // above observed_max_z
  map.integrate_voxels(1, "chair", 1.0, row(50, 10));
  EXPECT_TRUE(map.column_observed(55, 0));
}

TEST(LabelMapTest, InconsistentOptionsAreRejected) {
  FusionOptions o;
  o.deletion_threshold = 0.5;
  o.initial_confidence = 0.3;
  auto map = LabelMap::create(o);
  ASSERT_FALSE(map.has_value());
  EXPECT_EQ(map.error().code, FusionError::kInvalidOptions);
  o = FusionOptions();
  o.voxel_size = 0.0;
  EXPECT_FALSE(LabelMap::create(o).has_value());
}

TEST(LabelMapTest, SchemaNamesTheOptionsAndHoldsTheirRanges) {
  std::vector<std::string> names;
  for (const options::Field& f : FusionOptions::schema().fields()) names.push_back(f.name);
  EXPECT_EQ(names,
            (std::vector<std::string>{"voxel_size", "new_label_max_labelled", "initial_confidence",
                                      "confidence_increment", "confidence_decrement",
                                      "deletion_threshold", "max_confidence", "min_proposal_voxels",
                                      "observed_min_z", "observed_max_z"}));
  EXPECT_TRUE(FusionOptions().validate());
  FusionOptions o;
  o.confidence_increment = 0.0;  // must be > 0
  const auto r = o.validate();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, FusionError::kInvalidOptions);
  EXPECT_NE(r.error().message.find("confidence_increment"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace vantage::perception
