// neurodyn core: the scene inventory — every learned object in view, each with its pose, kept current.
//
// Sequential attention with inhibition of return, on top of the recogniser (recognizer.h). The loop
// alternates two kinds of attempt, each started from rest (the neurons and fields released):
//   search   any learned object, bottom-up. The shift input is biased down where the inhibition field
//            is active, so the loop settles on an object that is not yet in the inventory. A decision
//            becomes a new entry (or re-confirms a lost one of that label at that place).
//   revisit  one entry, top-down (Recognizer::setTarget with its label): its own place is drawn on
//            (a Gaussian bump on the shift input), the other entries' places are inhibited. A decision
//            confirms the entry at the pose found (a moved object's entry follows it); an attempt that
//            ends undecided is a miss.
// A search's decision is a proposal: where an object is. A verification attempt (a recogniser of its
// own, from rest, any object) then names it on the input cut to that place (the search's
// back-projection and a disc of the shape template's reach around it, everything else no feature),
// so that the surround, a texture or the neighbours, no longer takes part. A verification that names
// another object than the cut was made for cuts again by its own back-projection and names once more,
// until name and cut agree (three rounds at most); that decision is listed.
//
// Between attempts every entry is tracked: its view's shape template, turned as last confirmed, is
// fitted to the input's shape map within track_cells of its last place (refine.h's correlation) at
// least every track_period; a good fit confirms it there, so that an entry follows an object that is
// pushed or carried slowly and a still one needs no revisit attempt; a poor fit (the object gone,
// moved farther, or hidden) is a miss, and the entry is revisited.
//
// Entries are revisited in turn, the oldest visit first, whenever one is older than revisit_period;
// a search attempt follows every revisit, so a newly put down object is found while the entries are
// kept current. An entry is thus visited at least every max(revisit_period, entries x (revisit +
// search attempt)).
//
// The inhibition of return is a field of its own (dynamics.h's Field, on the shift field's grid) with
// its own time scale: its input is the back-projected shape of every tracked entry at its last
// confirmed pose, so its activation is a memory trace that builds up where objects are and decays
// where nothing is any more (an entry that is LOST no longer feeds it). Its output, times
// inhibition_strength, is subtracted from the recogniser's normalised shift input
// (Recognizer::setShiftBias).
//
// A search that finds an object of a label whose entry was missed by its last revisit, or is LOST,
// gives that entry the new place (the object was moved) instead of making a new one.
//
// An entry not confirmed for lost_after seconds, with a revisit missed since, is LOST; LOST for
// drop_after seconds it is dropped. Two instances of one label are two entries (instance 0, 1, ...).
//
// Time: step() takes the recogniser's iteration dt (its fields) and the scene clock's dt (the
// inhibition trace, the revisit period, the timeouts: the time that passed for this iteration, e.g. the
// frame interval divided by the iterations per frame). On still images both are the same. The core
// never reads a clock.
#pragma once
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "neurodyn/core/dynamics.h"
#include "neurodyn/core/features.h"
#include "neurodyn/core/memory.h"
#include "neurodyn/core/params.h"
#include "neurodyn/core/recognizer.h"

namespace neurodyn {

enum class EntryState { kTracked = 0, kLost = 1 };
const char* entryStateName(EntryState s);

/// One object of the scene.
struct SceneEntry {
  int id = 0;                ///< unique for the tracker's lifetime
  std::string label;
  int instance = 0;          ///< 0, 1, ... among the entries of this label
  EntryState state = EntryState::kTracked;
  int view = -1;             ///< the memory view of the last decision
  double confidence = 0;     ///< the recogniser's confidence at the last decision, 0..1
  cv::Point2d position;      ///< centre in the input image [px]
  double angle_deg = 0;      ///< (-180, 180], ccw as displayed, relative to the learned view
  double scale = 1;          ///< size relative to the learned view [ratio]
  double first_seen = 0;     ///< scene clock [s]
  double last_confirmed = 0; ///< scene clock [s]
  double last_visit = 0;     ///< scene clock [s] of the last attempt about this entry (or tracking that confirmed it)
  double last_track = 0;     ///< scene clock [s] of the last tracking fit
  bool missed = false;       ///< a revisit or the tracking has missed it since it was last confirmed
  double last_search = -1;   ///< scene clock [s] of the last search for its label on its behalf (-1: none)
  int confirmations = 0;
  int found_iterations = 0;  ///< iterations the attempt that created it took
  cv::Mat1f footprint;       ///< back-projected shape at the last confirmed pose (shift grid, 0..1)
};

/// What one iteration did.
struct SceneStep {
  enum class Activity { kSearch, kVerify, kRevisit };
  Activity activity = Activity::kSearch;
  int attended = -1;         ///< id of the entry revisited (-1 while searching)
  Estimate estimate;         ///< the recogniser's read-out of this iteration (the object attended)
  bool decided = false;      ///< the attempt ended with a decision in this iteration
  int created = -1;          ///< id of an entry made in this iteration, else -1
  int confirmed = -1;        ///< id of an entry confirmed in this iteration, else -1
};

class SceneTracker {
public:
  /// Validates params.scene (throws neurodyn::Error).
  explicit SceneTracker(const Params& params);

  /// An empty inventory, the fields and the inhibition trace at rest, the clock at 0.
  void reset();
  /// One iteration on this input. dt: the recogniser's time step [s]; clock_dt: the time that passed
  /// for the scene [s] (the same on still images). An empty memory gives an empty scene (no step).
  /// Throws neurodyn::Error for dt or clock_dt that are not positive numbers, or what the recogniser
  /// throws.
  SceneStep step(const FeatureMaps& maps, const Memory& memory, double dt, double clock_dt);
  SceneStep step(const FeatureMaps& maps, const Memory& memory, double dt) { return step(maps, memory, dt, dt); }

  const std::vector<SceneEntry>& entries() const { return entries_; }
  /// The entry with this id, or nullptr.
  const SceneEntry* entry(int id) const;
  /// The entry of `label` ("" any) that a caller looking for it should take: the most confident tracked
  /// one, ties (within 0.05) to the one nearest `centre` [px]; lost ones only when no tracked one is
  /// there; nullptr when there is none.
  const SceneEntry* pick(const std::string& label, cv::Point2d centre) const;
  /// Search attempts in a row that ended without a new entry (a still image is exhausted).
  int fruitlessSearches() const { return fruitless_searches_; }
  /// Whether each search looks for one label of `memory` at a time, in turn (few labels), rather than
  /// for any of them (scene.search_by_label_max).
  bool searchesByLabel(const Memory& memory) const {
    return static_cast<int>(memory.labels().size()) <= scene_.search_by_label_max;
  }
  /// Iterations since reset().
  long iterations() const { return iterations_; }
  double clock() const { return clock_; }
  /// The inhibition of return: the trace field, and the bias of the last step (grid size; empty before).
  const Field* inhibition() const { return inhibition_.get(); }
  const cv::Mat1f& bias() const { return bias_; }
  const Recognizer& recognizer() const { return recognizer_; }
  const SceneParams& params() const { return scene_; }
  /// Changes what may change while running (entries beyond max_entries are dropped, the least
  /// recently confirmed first). The inhibition field is rebuilt when its own parameters change.
  void setParams(const SceneParams& scene);

private:
  void startAttempt(const Memory& memory);
  void startVerification(const Estimate& proposal, const FeatureMaps& maps, const cv::Mat1b& cut);
  bool list(const Estimate& est, const FeatureMaps& maps, const Memory& memory);
  void endAttempt(const SceneStep& s, const FeatureMaps& maps, const Memory& memory);
  void confirm(SceneEntry& e, const Estimate& est, const FeatureMaps& maps, const Memory& memory);
  cv::Mat1f footprintOf(const Estimate& est, const FeatureMaps& maps, const Memory& memory) const;
  cv::Point2d toGrid(cv::Point2d image_px, const FeatureMaps& maps) const;
  double cellsApart(cv::Point2d a_px, cv::Point2d b_px, const FeatureMaps& maps) const;
  void updateStates();
  int freeInstance(const std::string& label) const;
  double shapeFit(const Estimate& est, const FeatureMaps& maps, const Memory& memory) const;
  /// The view's shape template of `e`, turned and sized as last confirmed; empty without one.
  cv::Mat1f templateOf(int view, double angle_deg, double scale, const Memory& memory) const;
  void track(const FeatureMaps& maps, const Memory& memory);
  double fitHere(const SceneEntry& e, const cv::Mat1f& t, const FeatureMaps& maps) const;

  Params params_;
  SceneParams scene_;
  Recognizer recognizer_;
  Recognizer verifier_;      // names a search's proposal on the input cut to its place
  FeatureMaps verify_maps_;
  std::string proposal_label_;  // what the cut being verified was made for
  Estimate proposal_;           // the search's decision that it was made from
  int search_label_index_ = -1; // the label the last search by label looked for
  bool last_search_for_missed_ = false;  // the last search looked for a missed entry's label
  bool search_by_label_ = false; // the attempt running is a search for one label
  int verify_rounds_ = 0;
  std::unique_ptr<Field> inhibition_;
  cv::Mat1f bias_;
  std::vector<SceneEntry> entries_;
  int next_id_ = 1;
  bool in_attempt_ = false;
  SceneStep::Activity activity_ = SceneStep::Activity::kSearch;
  int attended_ = -1;
  int attempt_iterations_ = 0;
  int decided_iterations_ = 0;
  bool last_was_attempt_ = false;  // an attempt has run since reset (activity_ says which)  // iterations in a row the attempt has been decided
  int fruitless_searches_ = 0;
  long iterations_ = 0;
  double clock_ = 0;
  const Memory* memory_ = nullptr;
  std::uint64_t memory_revision_ = 0;
};

}  // namespace neurodyn
