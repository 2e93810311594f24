#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "neurodyn/core/error.h"
#include "neurodyn/core/scene.h"
#include "test_util.h"

using namespace neurodyn;

namespace {

using neurodyn_test::kObjects;
using neurodyn_test::learnAll;
using neurodyn_test::Obj;

struct Placed { int object; cv::Point2d at; double angle; };

// The scene clock of a 30 Hz camera with three loop iterations per frame, as the nodelet runs it.
constexpr double kClockDt = 1.0 / 90;

cv::Mat scene(const std::vector<Placed>& objects, cv::Size size = {384, 384}) {
  cv::Mat out(size, CV_8UC3, cv::Scalar::all(0));
  for (const Placed& p : objects) {
    const Obj& o = kObjects[p.object];
    out = cv::max(out, neurodyn_test::syntheticObject(size, p.at, p.angle, o.a, o.b, o.variant));
  }
  return out;
}

// Steps until the still image is exhausted (two fruitless searches) or the budget is spent.
void runStill(SceneTracker& t, const FeatureMaps& maps, const Memory& m, int budget, double dt) {
  for (int i = 0; i < budget && t.fruitlessSearches() < 2; ++i) t.step(maps, m, dt, kClockDt);
}

void runFor(SceneTracker& t, const FeatureMaps& maps, const Memory& m, int iterations, double dt) {
  for (int i = 0; i < iterations; ++i) t.step(maps, m, dt, kClockDt);
}

const SceneEntry* findLabel(const SceneTracker& t, const std::string& label) {
  for (const SceneEntry& e : t.entries())
    if (e.label == label) return &e;
  return nullptr;
}

}  // namespace

// Inhibition of return: the first object decided is inhibited and released, the loop moves on and
// the second is found after it; each object is one entry at its place.
TEST(Scene, SecondObjectFoundAfterTheFirst) {
  const Params p;
  const Memory memory = learnAll(p);
  SceneTracker t(p);
  const std::vector<Placed> placed = {{0, {100, 110}, 20}, {1, {280, 260}, -30}};
  const FeatureMaps maps = computeFeatures(scene(placed), p.features);
  std::vector<int> created_at;
  for (int i = 0; i < 600 && t.fruitlessSearches() < 2; ++i) {
    const SceneStep s = t.step(maps, memory, p.dynamics.dt, kClockDt);
    if (s.created >= 0) created_at.push_back(i);
  }
  ASSERT_EQ(t.entries().size(), 2u);
  ASSERT_EQ(created_at.size(), 2u);
  EXPECT_LT(created_at[0], created_at[1]);
  const double step_px = p.histograms.grid_step * p.features.downsample;
  for (const Placed& o : placed) {
    const SceneEntry* e = findLabel(t, kObjects[o.object].label);
    ASSERT_NE(e, nullptr) << kObjects[o.object].label;
    EXPECT_LT(cv::norm(e->position - o.at), step_px) << e->label << " at " << e->position;
    EXPECT_LT(std::abs(wrapDegrees(e->angle_deg - o.angle)), 15.0) << e->label << " turned " << e->angle_deg;
    EXPECT_EQ(e->state, EntryState::kTracked);
    EXPECT_EQ(e->instance, 0);
  }
  // The inhibition field is up on both objects, down between them.
  const cv::Mat1f out = t.inhibition()->output();
  auto at = [&](cv::Point2d px) {
    const double s = p.features.downsample * p.histograms.grid_step;
    return out(std::clamp(cvRound(px.y / s), 0, out.rows - 1), std::clamp(cvRound(px.x / s), 0, out.cols - 1));
  };
  EXPECT_GT(at(placed[0].at), 0.9f);
  EXPECT_GT(at(placed[1].at), 0.9f);
  EXPECT_LT(at({300, 80}), 0.1f);
}

// Tracking confirms a still object again and again, and so do revisits where tracking is off; it
// never becomes a second entry.
TEST(Scene, NoEntryTwice) {
  for (const double track_cells : {2.0, 0.0}) {
    Params p;
    p.scene.track_cells = track_cells;
    const Memory memory = learnAll(p);
    SceneTracker t(p);
    const FeatureMaps maps = computeFeatures(scene({{2, {200, 180}, 10}}), p.features);
    int revisits = 0;
    for (int i = 0; i < 500; ++i)
      revisits += t.step(maps, memory, p.dynamics.dt, kClockDt).activity == SceneStep::Activity::kRevisit;
    ASSERT_EQ(t.entries().size(), 1u) << "track_cells " << track_cells;
    const SceneEntry& e = t.entries()[0];
    EXPECT_EQ(e.label, "yellow-triangle");
    EXPECT_EQ(e.state, EntryState::kTracked);
    if (track_cells > 0) {
      EXPECT_LT(t.clock() - e.last_confirmed, 2 * p.scene.track_period + kClockDt) << "confirmed by tracking";
    } else {
      EXPECT_GT(e.confirmations, 3) << "revisited and confirmed";
      EXPECT_GT(revisits, 0);
    }
  }
}

// An object pushed slowly (a hand at 8 cm/s seen at 30 Hz: a few pixels a frame) is followed by
// tracking: its entry stays on it all the way, never missed, never a second entry.
TEST(Scene, PushedObjectIsFollowedByTracking) {
  const Params p;
  const Memory memory = learnAll(p);
  SceneTracker t(p);
  const double dt = p.dynamics.dt;
  cv::Point2d at(110, 120);
  runStill(t, computeFeatures(scene({{0, at, 0}, {2, {280, 280}, 0}}), p.features), memory, 600, dt);
  ASSERT_EQ(t.entries().size(), 2u);
  const SceneEntry* before = findLabel(t, "red-L");
  ASSERT_NE(before, nullptr);
  const int id = before->id;
  double worst = 0;
  for (int frame = 0; frame < 40; ++frame) {
    at.x += 3;  // 120 px in all
    runFor(t, computeFeatures(scene({{0, at, 0}, {2, {280, 280}, 0}}), p.features), memory, 3, dt);
    const SceneEntry* e = t.entry(id);
    ASSERT_NE(e, nullptr) << "frame " << frame;
    EXPECT_FALSE(e->missed) << "frame " << frame;
    worst = std::max(worst, cv::norm(e->position - at));
  }
  const double step_px = p.histograms.grid_step * p.features.downsample;
  EXPECT_LT(worst, 2 * step_px) << "the entry lags the object by at most a frame's push and a cell";
  EXPECT_LT(cv::norm(t.entry(id)->position - at), step_px);
  EXPECT_EQ(t.entries().size(), 2u);
}

// An object taken away: its entry is LOST after lost_after, the inhibition trace at its place decays,
// the entry is dropped after drop_after; put back, it is listed again.
TEST(Scene, GoneObjectIsLostTraceDecaysThenDropped) {
  Params p;
  p.scene.lost_after = 1.0;
  p.scene.drop_after = 4.0;
  const Memory memory = learnAll(p);
  SceneTracker t(p);
  const double dt = p.dynamics.dt;
  const cv::Point2d at(150, 200);
  const FeatureMaps with = computeFeatures(scene({{1, at, 0}}), p.features);
  runFor(t, with, memory, 150, dt);
  ASSERT_EQ(t.entries().size(), 1u);
  const int id = t.entries()[0].id;
  const double s = p.features.downsample * p.histograms.grid_step;
  const cv::Point cell(cvRound(at.x / s), cvRound(at.y / s));
  EXPECT_GT(t.inhibition()->output()(cell), 0.9f);

  const FeatureMaps empty = computeFeatures(cv::Mat(384, 384, CV_8UC3, cv::Scalar::all(0)), p.features);
  const double gone_at = t.clock();
  double lost_at = -1, decayed_at = -1;
  while (t.clock() - gone_at < 3.0) {
    t.step(empty, memory, dt, kClockDt);
    const SceneEntry* e = t.entry(id);
    ASSERT_NE(e, nullptr) << "at " << t.clock() - gone_at << " s, " << t.entries().size() << " entries";
    if (lost_at < 0 && e->state == EntryState::kLost) lost_at = t.clock() - gone_at;
    if (decayed_at < 0 && t.inhibition()->output()(cell) < 0.5f) decayed_at = t.clock() - gone_at;
  }
  EXPECT_GE(gone_at + lost_at - t.entry(id)->last_confirmed, p.scene.lost_after - 1e-9)
      << "not before lost_after since its last confirmation";
  EXPECT_LT(lost_at, 2.0);
  ASSERT_GT(decayed_at, 0) << "the trace decays once nothing is there";
  EXPECT_GT(decayed_at, lost_at) << "it decays after the entry stopped feeding it";
  EXPECT_LT(decayed_at - lost_at, 3 * p.scene.inhibition.tau);
  runFor(t, empty, memory, static_cast<int>(2.0 / kClockDt), dt);
  EXPECT_EQ(t.entry(id), nullptr) << "dropped after drop_after";
  EXPECT_TRUE(t.entries().empty());
  runFor(t, with, memory, 150, dt);
  ASSERT_EQ(t.entries().size(), 1u) << "put back: listed again";
  EXPECT_EQ(t.entries()[0].label, "blue-disc");
}

// A revisit confirms its entry only near its place: the object gone from there and one like it far
// away, a revisit's decision on that one is a miss; the search then finds it and, the entry missed,
// moves it there (its naming is the stricter).
TEST(Scene, RevisitConfirmsOnlyNearItsPlace) {
  Params p;
  p.scene.revisit_period = 0;  // a revisit after every search
  const Memory memory = learnAll(p);
  SceneTracker t(p);
  const double dt = p.dynamics.dt;
  const cv::Point2d a(110, 110), b(280, 270);
  runFor(t, computeFeatures(scene({{1, a, 0}}), p.features), memory, 150, dt);
  ASSERT_EQ(t.entries().size(), 1u);
  const int id = t.entries()[0].id;
  const double step_px = p.histograms.grid_step * p.features.downsample;
  ASSERT_LT(cv::norm(t.entries()[0].position - a), step_px);
  const FeatureMaps there = computeFeatures(scene({{1, b, 0}}), p.features);
  int revisits = 0;
  for (int i = 0; i < 600; ++i) {
    const cv::Point2d before = t.entry(id) ? t.entry(id)->position : cv::Point2d(-1, -1);
    const SceneStep s = t.step(there, memory, dt, kClockDt);
    if (s.activity != SceneStep::Activity::kRevisit || s.attended != id) continue;
    ++revisits;
    ASSERT_NE(t.entry(id), nullptr);
    EXPECT_LT(cv::norm(t.entry(id)->position - before), p.scene.revisit_reach_cells * step_px + 1e-9)
        << "a revisit moved its entry from " << before << " to " << t.entry(id)->position;
  }
  EXPECT_GT(revisits, 0);
  ASSERT_EQ(t.entries().size(), 1u) << "one object, one entry";
  EXPECT_EQ(t.entries()[0].id, id) << "the entry followed it";
  EXPECT_LT(cv::norm(t.entries()[0].position - b), step_px) << t.entries()[0].position;
}

// A moved object's entry follows it: the same entry at the new place.
TEST(Scene, MovedObjectKeepsItsEntry) {
  const Params p;
  const Memory memory = learnAll(p);
  SceneTracker t(p);
  const double dt = p.dynamics.dt;
  runFor(t, computeFeatures(scene({{0, {120, 120}, 0}, {2, {280, 280}, 0}}), p.features), memory, 200, dt);
  ASSERT_EQ(t.entries().size(), 2u);
  const SceneEntry* before = findLabel(t, "red-L");
  ASSERT_NE(before, nullptr);
  const int id = before->id;
  // Pushed by 20 px a frame, three iterations per frame.
  cv::Point2d at(120, 120);
  for (int frame = 0; frame < 60; ++frame) {
    if (at.x < 220) at.x += 4;
    runFor(t, computeFeatures(scene({{0, at, 0}, {2, {280, 280}, 0}}), p.features), memory, 3, dt);
  }
  runFor(t, computeFeatures(scene({{0, at, 0}, {2, {280, 280}, 0}}), p.features), memory, 60, dt);
  ASSERT_EQ(t.entries().size(), 2u);
  const SceneEntry* after = t.entry(id);
  ASSERT_NE(after, nullptr) << "the same entry";
  EXPECT_EQ(after->state, EntryState::kTracked);
  EXPECT_LT(cv::norm(after->position - at), 10.0) << "at " << after->position << ", the object at " << at;
}

// An object moved farther between two tracking fits than their window reaches (frames far apart on
// a slow computer), found by the search before tracking or a revisit has missed it: the entry follows
// it, no second entry is made; the other object's entry stays where it is.
TEST(Scene, JumpBeyondTrackingKeepsItsEntry) {
  Params p;
  p.scene.track_period = 60;     // no tracking fit after the listing ...
  p.scene.revisit_period = 1e3; // ... and no revisit: only the search sees the move
  const Memory memory = learnAll(p);
  SceneTracker t(p);
  const double dt = p.dynamics.dt;
  runStill(t, computeFeatures(scene({{0, {110, 120}, 0}, {2, {280, 280}, 0}}), p.features), memory, 600, dt);
  ASSERT_EQ(t.entries().size(), 2u);
  const int id = findLabel(t, "red-L")->id;
  const int other = findLabel(t, "yellow-triangle")->id;
  const cv::Point2d at(270, 110);  // 160 px: many cells beyond same_place_cells and track_cells
  const double step_px = p.histograms.grid_step * p.features.downsample;
  ASSERT_GT(cv::norm(at - t.entry(id)->position), 2 * p.scene.same_place_cells * step_px);
  const FeatureMaps maps = computeFeatures(scene({{0, at, 0}, {2, {280, 280}, 0}}), p.features);
  for (int i = 0; i < 600 && cv::norm(t.entry(id)->position - at) > step_px; ++i) {
    t.step(maps, memory, dt, kClockDt);
    ASSERT_NE(t.entry(id), nullptr) << "iteration " << i;
  }
  EXPECT_LT(cv::norm(t.entry(id)->position - at), step_px) << "the entry followed it: " << t.entry(id)->position;
  runStill(t, maps, memory, 600, dt);
  EXPECT_EQ(t.entries().size(), 2u) << "one entry per object";
  ASSERT_NE(t.entry(other), nullptr);
  EXPECT_LT(cv::norm(t.entry(other)->position - cv::Point2d(280, 280)), step_px);
}

// An object taken from its place and put down far away while its entry is missed: the next searches
// look for its label before they go round every label known (seven here), and the entry follows it
// within two search attempts of being missed; no second entry is made.
TEST(Scene, AMissedEntrysLabelIsSearchedFirst) {
  Params p;
  Memory memory = learnAll(p);
  // Four more labels, not on the table: the round of searches by label is seven attempts long.
  const cv::Scalar extra[][2] = {{{90, 200, 40}, {200, 40, 200}}, {{220, 220, 220}, {40, 40, 120}},
                                 {{60, 120, 60}, {230, 200, 120}}, {{150, 90, 250}, {30, 160, 90}}};
  const char* names[] = {"green-L", "grey-disc", "olive-triangle", "pink-L"};
  for (int k = 0; k < 4; ++k)
    memory.learn(neurodyn_test::syntheticObject({128, 128}, {63.5, 63.5}, 0, extra[k][0], extra[k][1], k % 3), names[k],
                 {63.5, 63.5});
  ASSERT_EQ(memory.labels().size(), 7u);
  SceneTracker t(p);
  const double dt = p.dynamics.dt;
  runStill(t, computeFeatures(scene({{0, {110, 120}, 0}, {2, {280, 280}, 0}}), p.features), memory, 900, dt);
  ASSERT_EQ(t.entries().size(), 2u);
  const int id = findLabel(t, "red-L")->id;
  // Taken away: once tracking or a revisit has missed it, every other search looks for it (of seven
  // labels in turn, one search in seven would).
  const FeatureMaps gone = computeFeatures(scene({{2, {280, 280}, 0}}), p.features);
  int searching = 0, for_it = 0;
  for (int i = 0; i < 400; ++i) {
    const bool missed = t.entry(id)->missed;
    const SceneStep s = t.step(gone, memory, dt, kClockDt);
    ASSERT_NE(t.entry(id), nullptr) << "iteration " << i;
    if (missed && s.activity == SceneStep::Activity::kSearch) ++searching, for_it += s.estimate.label == "red-L";
  }
  ASSERT_TRUE(t.entry(id)->missed);
  ASSERT_GT(searching, 0);
  EXPECT_GT(for_it, 0.4 * searching) << for_it << " of " << searching << " search iterations looked for it";
  // Put down 160 px away: found there by the next search for it.
  const cv::Point2d at(270, 110);
  const FeatureMaps maps = computeFeatures(scene({{0, at, 0}, {2, {280, 280}, 0}}), p.features);
  const double step_px = p.histograms.grid_step * p.features.downsample;
  const int attempt = p.scene.search_iterations + p.scene.verify_iterations + p.scene.revisit_iterations;
  int iterations = 0;
  for (; iterations < 2 * attempt && cv::norm(t.entry(id)->position - at) > step_px; ++iterations) {
    t.step(maps, memory, dt, kClockDt);
    ASSERT_NE(t.entry(id), nullptr) << "iteration " << iterations;
  }
  EXPECT_LT(cv::norm(t.entry(id)->position - at), step_px)
      << "the entry followed it within " << 2 * attempt << " iterations: at " << t.entry(id)->position;
  runStill(t, maps, memory, 600, dt);
  EXPECT_EQ(t.entries().size(), 2u) << "one entry per object";
}

// Two instances of one object are two entries.
TEST(Scene, TwoInstancesAreTwoEntries) {
  const Params p;
  const Memory memory = learnAll(p);
  SceneTracker t(p);
  const FeatureMaps maps = computeFeatures(scene({{1, {100, 100}, 0}, {1, {280, 270}, 45}}), p.features);
  runStill(t, maps, memory, 600, p.dynamics.dt);
  ASSERT_EQ(t.entries().size(), 2u);
  std::map<int, cv::Point2d> by_instance;
  for (const SceneEntry& e : t.entries()) {
    EXPECT_EQ(e.label, "blue-disc");
    by_instance[e.instance] = e.position;
  }
  ASSERT_EQ(by_instance.size(), 2u);
  EXPECT_GT(cv::norm(by_instance[0] - by_instance[1]), 100.0);
  const SceneEntry* nearest = t.pick("blue-disc", {270, 270});
  ASSERT_NE(nearest, nullptr);
  EXPECT_EQ(t.pick("no-such", {0, 0}), nullptr);
}

// An empty memory is an empty scene, not an error; bad time steps are errors.
TEST(Scene, EmptyMemoryIsAnEmptyScene) {
  const Params p;
  const Memory memory(p);
  SceneTracker t(p);
  const FeatureMaps maps = computeFeatures(scene({{0, {100, 100}, 0}}), p.features);
  EXPECT_NO_THROW(runFor(t, maps, memory, 5, p.dynamics.dt));
  EXPECT_TRUE(t.entries().empty());
  EXPECT_THROW(t.step(maps, memory, 0.0), Error);
  EXPECT_THROW(t.step(maps, memory, p.dynamics.dt, std::nan("")), Error);
}

// Scene parameters round-trip through the YAML and are range-checked.
TEST(Scene, ParametersReadBackAndAreChecked) {
  Params p;
  p.scene.max_entries = 3;
  p.scene.revisit_period = 0.25;
  p.scene.inhibition.tau = 2.0;
  const Params q = parseParams(toYaml(p), "written");
  EXPECT_EQ(q.scene.max_entries, 3);
  EXPECT_DOUBLE_EQ(q.scene.revisit_period, 0.25);
  EXPECT_DOUBLE_EQ(q.scene.inhibition.tau, 2.0);
  EXPECT_THROW(parseParams("scene: {max_entries: -1}", "bad"), Error);
  EXPECT_THROW(parseParams("scene: {lost_after: 5.0, drop_after: 1.0}", "bad"), Error);
  EXPECT_THROW(parseParams("scene: {typo: 1}", "bad"), Error);
  const Params file = loadParams(std::string(NEURODYN_SOURCE_DIR) + "/config/recognizer.yaml");
  EXPECT_EQ(toYaml(file), toYaml(Params())) << "config/recognizer.yaml holds the defaults";
}
