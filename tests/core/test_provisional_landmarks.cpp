// The tentative list on hand-made sighting sequences: what confirms, what expires, what
// pairs with what.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <vector>

#include "core/provisional_landmarks.hpp"
#include "core/range_bearing.hpp"

namespace slamlab {
namespace {

using Kind = ProvisionalOutcome::Kind;

ProvisionalRules rules(int confirm, double window_s,
                       AssociationMethod method = AssociationMethod::kNearest) {
  ProvisionalParams p;
  p.confirm_sightings = confirm;
  p.confirm_window_s = window_s;
  AssociationParams a;
  a.method = method;
  return ProvisionalRules(p, a, Eigen::Vector2d(0.01 * 0.01, 0.01 * 0.01).asDiagonal());
}

// A sighting of the point at `target_m` from `pose`.
ProvisionalOffer offer_of(const Eigen::Vector2d& target_m, const Pose2& pose = Pose2::Zero(),
                          int sensor_id = 0, int signature = 0) {
  ProvisionalOffer o;
  o.z = observe_landmark(pose, target_m);
  o.frame_pose = pose;
  o.world_pose = pose;
  o.signature = signature;
  o.sensor_id = sensor_id;
  return o;
}

int next_id = 100;
int new_id(std::size_t) { return next_id++; }

TEST(ProvisionalList, ConfirmsOnTheNthSightingWithinTheWindow) {
  const ProvisionalRules r = rules(3, 1.0);
  ProvisionalList list;
  std::vector<ProvisionalLandmark> confirmed;
  const Eigen::Vector2d target(1.0, 0.5);
  const std::vector<Kind> expected{Kind::kStarted, Kind::kPaired, Kind::kConfirmed};
  int id = -1;
  for (int k = 0; k < 3; ++k) {
    const double t = 0.5 * k;  // the third exactly at the end of the window
    EXPECT_TRUE(list.expire(r, t).empty());
    // Seen from a robot that drives on: the frame moves, the point stays.
    const Pose2 pose(0.1 * k, 0.0, 0.05 * k);
    const auto out = list.observe(r, t, {offer_of(target, pose)}, new_id, &confirmed);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].kind, expected[static_cast<std::size_t>(k)]);
    if (k == 0) id = out[0].id;
    EXPECT_EQ(out[0].id, id);
    EXPECT_EQ(list.landmarks().size(), k < 2 ? 1u : 0u);
  }
  ASSERT_EQ(confirmed.size(), 1u);
  EXPECT_EQ(confirmed[0].id, id);
  ASSERT_EQ(confirmed[0].sightings.size(), 3u);
  EXPECT_EQ(confirmed[0].sightings[2].frame_pose, Pose2(0.2, 0.0, 0.1));
  EXPECT_NEAR((confirmed[0].mean_m - target).norm(), 0.0, 1e-12);
  EXPECT_EQ(list.started(), 1);
  EXPECT_EQ(list.confirmed(), 1);
  EXPECT_EQ(list.expired(), 0);
}

TEST(ProvisionalList, ExpiresWhenTheWindowClosesUnconfirmed) {
  const ProvisionalRules r = rules(3, 1.0);
  ProvisionalList list;
  std::vector<ProvisionalLandmark> confirmed;
  const Eigen::Vector2d target(1.0, 0.5);
  const auto first = list.observe(r, 0.0, {offer_of(target)}, new_id, &confirmed);
  list.observe(r, 0.6, {offer_of(target)}, new_id, &confirmed);
  EXPECT_TRUE(list.expire(r, 1.0).empty());  // still open at exactly the window
  const std::vector<int> gone = list.expire(r, 1.05);
  ASSERT_EQ(gone.size(), 1u);
  EXPECT_EQ(gone[0], first[0].id);
  EXPECT_TRUE(list.landmarks().empty());
  // A sighting after it starts afresh.
  const auto again = list.observe(r, 1.05, {offer_of(target)}, new_id, &confirmed);
  EXPECT_EQ(again[0].kind, Kind::kStarted);
  EXPECT_NE(again[0].id, first[0].id);
  EXPECT_TRUE(confirmed.empty());
  EXPECT_EQ(list.started(), 2);
  EXPECT_EQ(list.expired(), 1);
}

TEST(ProvisionalList, PairsOnlyWithinTheGateAndOneToOne) {
  const ProvisionalRules r = rules(2, 1.0);
  ProvisionalList list;
  std::vector<ProvisionalLandmark> confirmed;
  const Eigen::Vector2d a(1.0, 0.0), b(1.0, 0.2);
  list.observe(r, 0.0, {offer_of(a), offer_of(b)}, new_id, &confirmed);
  ASSERT_EQ(list.landmarks().size(), 2u);
  // 5 cm from a (5 sensor sigmas): no pairing, a third landmark; two sightings of b in one
  // scan: one pairs, the other starts one.
  const auto out = list.observe(r, 0.1,
                                {offer_of(a + Eigen::Vector2d(0.0, 0.05)), offer_of(b),
                                 offer_of(b + Eigen::Vector2d(0.002, 0.0))},
                                new_id, &confirmed);
  EXPECT_EQ(out[0].kind, Kind::kStarted);
  EXPECT_EQ(out[1].kind, Kind::kConfirmed);
  EXPECT_EQ(out[2].kind, Kind::kStarted);
  ASSERT_EQ(confirmed.size(), 1u);
  EXPECT_NEAR((confirmed[0].mean_m - b).norm(), 0.0, 1e-12);
  EXPECT_EQ(list.landmarks().size(), 3u);  // a, the one near a, the second b
}

TEST(ProvisionalList, SignaturesMustAgree) {
  const ProvisionalRules r = rules(2, 1.0);
  ProvisionalList list;
  std::vector<ProvisionalLandmark> confirmed;
  const Eigen::Vector2d a(1.0, 0.0);
  list.observe(r, 0.0, {offer_of(a, Pose2::Zero(), 0, 3)}, new_id, &confirmed);
  const auto other = list.observe(r, 0.1, {offer_of(a, Pose2::Zero(), 0, 4)}, new_id, &confirmed);
  EXPECT_EQ(other[0].kind, Kind::kStarted);
  const auto same = list.observe(r, 0.2, {offer_of(a, Pose2::Zero(), 0, 3)}, new_id, &confirmed);
  EXPECT_EQ(same[0].kind, Kind::kConfirmed);
}

TEST(ProvisionalList, KnownIdentitiesPairByIdAlone) {
  const ProvisionalRules r = rules(2, 1.0, AssociationMethod::kKnown);
  ProvisionalList list;
  std::vector<ProvisionalLandmark> confirmed;
  const auto first = list.observe(
      r, 0.0, {offer_of({1.0, 0.0}, Pose2::Zero(), 7), offer_of({2.0, 0.0}, Pose2::Zero(), 7)},
      new_id, &confirmed);
  EXPECT_EQ(first[0].kind, Kind::kStarted);
  EXPECT_EQ(first[0].id, 7);                 // the sensor's id
  EXPECT_EQ(first[1].kind, Kind::kIgnored);  // a second sighting of it in one scan
  // Far from the first position, but the same id.
  const auto second =
      list.observe(r, 0.1, {offer_of({0.0, 3.0}, Pose2::Zero(), 7)}, new_id, &confirmed);
  EXPECT_EQ(second[0].kind, Kind::kConfirmed);
  ASSERT_EQ(confirmed.size(), 1u);
  EXPECT_EQ(confirmed[0].id, 7);
}

TEST(ProvisionalList, SightingReadFromAnotherPose) {
  const ProvisionalSighting s{Eigen::Vector2d(1.5, 0.3), Pose2(0.2, -0.1, 0.4),
                              Eigen::Matrix3d::Zero()};
  EXPECT_EQ(provisional_sighting_from(s, s.frame_pose), s.z);  // exactly, not just nearly
  const Pose2 now(0.5, 0.2, -0.3);
  const Eigen::Vector2d point = landmark_from_sighting(s.frame_pose, s.z);
  const Eigen::Vector2d seen = provisional_sighting_from(s, now);
  EXPECT_NEAR((landmark_from_sighting(now, seen) - point).norm(), 0.0, 1e-12);
}

TEST(ProvisionalParams, Checks) {
  ProvisionalParams p;
  EXPECT_FALSE(p.enabled());
  std::string why;
  EXPECT_TRUE(p.is_valid(&why));
  p.confirm_sightings = 0;
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("confirm_sightings"), std::string::npos);
  p.confirm_sightings = 3;
  EXPECT_TRUE(p.enabled());
  p.confirm_window_s = 0.0;
  EXPECT_FALSE(p.is_valid(&why));
  EXPECT_NE(why.find("confirm_window_s"), std::string::npos);
}

}  // namespace
}  // namespace slamlab
