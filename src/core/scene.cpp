#include "neurodyn/core/scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "neurodyn/core/error.h"
#include "neurodyn/core/receptive_field.h"
#include "neurodyn/core/refine.h"
#include "neurodyn/core/shape.h"

namespace neurodyn {

namespace {
// Tracking moves an entry only to a fit better than at its place by this (correlation).
constexpr double kTrackMoveMargin = 0.05;
}  // namespace

const char* entryStateName(EntryState s) { return s == EntryState::kTracked ? "tracked" : "lost"; }

SceneTracker::SceneTracker(const Params& params)
    : params_(params), scene_(params.scene), recognizer_(params), verifier_(params) {
  validateScene(scene_);
}

void SceneTracker::reset() {
  recognizer_.setShiftBias(cv::Mat1f());
  recognizer_.reset();
  verifier_.reset();
  verify_maps_ = FeatureMaps();
  inhibition_.reset();
  bias_.release();
  entries_.clear();
  in_attempt_ = false;
  activity_ = SceneStep::Activity::kSearch;
  attended_ = -1;
  attempt_iterations_ = 0;
  last_was_attempt_ = false;
  search_label_index_ = -1;
  last_search_for_missed_ = false;
  search_by_label_ = false;
  fruitless_searches_ = 0;
  iterations_ = 0;
  clock_ = 0;
}

void SceneTracker::setParams(const SceneParams& scene) {
  validateScene(scene);
  const bool field_changed = std::memcmp(&scene.inhibition, &scene_.inhibition, sizeof(FieldParams)) != 0;
  scene_ = scene;
  params_.scene = scene;
  if (field_changed) inhibition_.reset();
  while (static_cast<int>(entries_.size()) > scene_.max_entries) {
    auto oldest = std::min_element(entries_.begin(), entries_.end(), [](const SceneEntry& a, const SceneEntry& b) {
      return a.last_confirmed < b.last_confirmed;
    });
    if (oldest->id == attended_) in_attempt_ = false;
    entries_.erase(oldest);
  }
}

const SceneEntry* SceneTracker::entry(int id) const {
  for (const SceneEntry& e : entries_)
    if (e.id == id) return &e;
  return nullptr;
}

const SceneEntry* SceneTracker::pick(const std::string& label, cv::Point2d centre) const {
  const SceneEntry* best = nullptr;
  for (const SceneEntry& e : entries_) {
    if (!label.empty() && e.label != label) continue;
    if (!best) {
      best = &e;
      continue;
    }
    const bool tracked = e.state == EntryState::kTracked, best_tracked = best->state == EntryState::kTracked;
    if (tracked != best_tracked) {
      if (tracked) best = &e;
      continue;
    }
    if (std::abs(e.confidence - best->confidence) > 0.05) {
      if (e.confidence > best->confidence) best = &e;
    } else if (cv::norm(e.position - centre) < cv::norm(best->position - centre)) {
      best = &e;
    }
  }
  return best;
}

cv::Point2d SceneTracker::toGrid(cv::Point2d p, const FeatureMaps& maps) const {
  const Grid g = Grid::over(maps.size(), params_.histograms.grid_step);
  const cv::Point2d map_px((p.x + 0.5) / maps.scale_x - 0.5, (p.y + 0.5) / maps.scale_y - 0.5);
  return {(map_px.x - g.x0) / g.step, (map_px.y - g.y0) / g.step};
}

double SceneTracker::cellsApart(cv::Point2d a, cv::Point2d b, const FeatureMaps& maps) const {
  return cv::norm(toGrid(a, maps) - toGrid(b, maps));
}

// The decided object's back-projected shape (the recogniser's mask, map resolution) sampled at the
// shift grid's centres; a disc of half the template's side where the recogniser made none.
cv::Mat1f SceneTracker::footprintOf(const Estimate& est, const FeatureMaps& maps, const Memory& memory) const {
  const Grid g = Grid::over(maps.size(), params_.histograms.grid_step);
  cv::Mat1f out(g.rows, g.cols, 0.0f);
  const cv::Mat1b& mask = recognizer_.mask();
  if (!mask.empty() && mask.size() == maps.size() && cv::countNonZero(mask) > 0) {
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c) {
        const cv::Point2d p = g.centre(c, r);
        const int x = std::clamp(cvRound(p.x), 0, mask.cols - 1), y = std::clamp(cvRound(p.y), 0, mask.rows - 1);
        out(r, c) = mask(y, x) ? 1.0f : 0.0f;
      }
    return out;
  }
  const cv::Point2d centre = toGrid(est.position, maps);
  const double radius = 0.5 * params_.histograms.shape_cells / 2.0 * std::max(0.1, est.scale);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      if (std::hypot(c - centre.x, r - centre.y) <= radius) out(r, c) = 1.0f;
  return out;
}

// How well the decided view's shape template, turned as decided, fits the input's shape map there
// (normalised correlation coefficient, -1..1, the best within a grid cell): an object that is there
// fits (about 0.85 to 1 on the simulation), the table where it was does not (about 0.15), so that the
// attraction of a revisit cannot confirm an object that is gone.
double SceneTracker::shapeFit(const Estimate& est, const FeatureMaps& maps, const Memory& memory) const {
  const cv::Mat1f t = templateOf(est.view, est.angle_deg, est.scale, memory);
  if (t.empty()) return -1;
  RefineParams rp = params_.refine;
  rp.min_score = -1;
  rp.search_cells = 1;
  const Refinement r = refinePosition(maps.shape, t, params_.histograms.grid_step, maps.toMap(est.position), rp);
  return r.score;
}

cv::Mat1f SceneTracker::templateOf(int view, double angle_deg, double scale, const Memory& memory) const {
  if (view < 0 || view >= static_cast<int>(memory.size())) return cv::Mat1f();
  const View& v = memory.views()[view];
  if (v.shape.empty()) return cv::Mat1f();
  cv::Mat1f t = rotateTemplate(v.shape, wrapDegrees(angle_deg - v.angle_deg));
  if (std::isfinite(scale) && scale > 0 && std::abs(scale - 1.0) > 1e-3) t = scaleTemplate(t, scale);
  return t;
}

// Tracking: every entry due (track_period) is fitted where it was last confirmed, within track_cells;
// the fit's peak inside that window and at least track_fit confirms the entry there and moves its
// footprint along; else the entry is missed (a revisit attempt decides; LOST after lost_after). A
// LOST entry whose object is back at its place is revived. The entry a revisit attends is left to it.
void SceneTracker::track(const FeatureMaps& maps, const Memory& memory) {
  if (scene_.track_cells <= 0) return;
  RefineParams rp = params_.refine;
  rp.min_score = scene_.track_fit;
  rp.search_cells = scene_.track_cells;
  const int step = params_.histograms.grid_step;
  for (SceneEntry& e : entries_) {
    if (clock_ - e.last_track < scene_.track_period) continue;
    if (in_attempt_ && activity_ == SceneStep::Activity::kRevisit && e.id == attended_) continue;
    e.last_track = clock_;
    const cv::Mat1f t = templateOf(e.view, e.angle_deg, e.scale, memory);
    if (t.empty()) continue;
    const Refinement r = refinePosition(maps.shape, t, step, maps.toMap(e.position), rp);
    // Where it fits at its place about as well as anywhere in the window, it stays where the last
    // decision put it (a still object keeps the recogniser's read-out; a neighbour touching it does
    // not pull it over); it moves only to a clearly better fit.
    const double here = fitHere(e, t, maps);
    const bool stays = here >= scene_.track_fit && !(r.valid && r.score > here + kTrackMoveMargin);
    if (!stays && !(r.valid && r.score >= scene_.track_fit)) {
      if (e.state == EntryState::kTracked) e.missed = true;
      continue;
    }
    const cv::Point2d p = stays ? e.position : maps.toImage(r.map_px);
    const cv::Point2d d = toGrid(p, maps) - toGrid(e.position, maps);
    if (!e.footprint.empty() && cv::norm(d) > 1e-3) {
      const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, d.x, 0, 1, d.y);
      cv::Mat1f moved;
      cv::warpAffine(e.footprint, moved, shift, e.footprint.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
      e.footprint = moved;
    }
    e.position = p;
    e.state = EntryState::kTracked;
    e.last_confirmed = clock_;
    // An entry a revisit has confirmed once needs no more revisits while tracking confirms it; a new
    // one is revisited first (a revisit corrects a listing on the wrong object or at the wrong turn).
    if (e.confirmations >= 2) e.last_visit = clock_;
    e.missed = false;
  }
}

// How well an entry's view, turned as last confirmed (template t), fits the input's shape map at its
// place, within half a grid cell (normalised correlation, -1..1).
double SceneTracker::fitHere(const SceneEntry& e, const cv::Mat1f& t, const FeatureMaps& maps) const {
  RefineParams rp = params_.refine;
  rp.min_score = -1;
  rp.search_cells = 0.5;
  return refinePosition(maps.shape, t, params_.histograms.grid_step, maps.toMap(e.position), rp).score;
}

int SceneTracker::freeInstance(const std::string& label) const {
  for (int k = 0;; ++k) {
    bool used = false;
    for (const SceneEntry& e : entries_) used |= e.label == label && e.instance == k;
    if (!used) return k;
  }
}

void SceneTracker::confirm(SceneEntry& e, const Estimate& est, const FeatureMaps& maps, const Memory& memory) {
  e.state = EntryState::kTracked;
  e.view = est.view;
  e.confidence = est.confidence;
  e.position = est.position;
  e.angle_deg = est.angle_deg;
  e.scale = est.scale;
  e.last_confirmed = clock_;
  e.last_visit = clock_;
  e.last_track = clock_;
  e.missed = false;
  ++e.confirmations;
  e.footprint = footprintOf(est, maps, memory);
}

void SceneTracker::startAttempt(const Memory& memory) {
  // The entry whose last visit is the oldest, if it is due; else the search. A revisit is followed by
  // a search attempt even when more are due, so that the search is never starved: every entry is
  // visited within max(revisit_period, entries x (revisit_iterations + search_iterations) iterations).
  SceneEntry* due = nullptr;
  if (activity_ != SceneStep::Activity::kRevisit || !last_was_attempt_)
    for (SceneEntry& e : entries_)
      if (clock_ - e.last_visit >= scene_.revisit_period && (!due || e.last_visit < due->last_visit)) due = &e;
  last_was_attempt_ = true;
  if (due) {
    activity_ = SceneStep::Activity::kRevisit;
    attended_ = due->id;
    recognizer_.setTarget(due->label, memory);
  } else {
    activity_ = SceneStep::Activity::kSearch;
    attended_ = -1;
    // Few objects known: the search looks for one of them at a time, in turn (top-down: the backward
    // pathway predicts it, and every turn is tried at every place, so that a round object decides
    // too); many: for any of them at once.
    // An entry its revisit or tracking has missed (moved, hidden, or LOST): every other search looks
    // for its label first, the one searched for longest ago, so that a pushed or hidden object is
    // found again before the round of every label comes to it (a LOST entry is dropped after
    // drop_after), and the listing of new objects still goes on in between.
    const std::vector<std::string> labels = memory.labels();
    SceneEntry* missed = nullptr;
    if (!last_search_for_missed_)
      for (SceneEntry& e : entries_)
        if (e.missed && std::find(labels.begin(), labels.end(), e.label) != labels.end() &&
            (!missed || e.last_search < missed->last_search))
          missed = &e;
    last_search_for_missed_ = missed != nullptr;
    if (missed) {
      missed->last_search = clock_;
      recognizer_.setTarget(missed->label, memory);
      search_by_label_ = true;
    } else if (searchesByLabel(memory)) {
      search_label_index_ = (search_label_index_ + 1) % static_cast<int>(labels.size());
      recognizer_.setTarget(labels[search_label_index_], memory);
      search_by_label_ = true;
    } else {
      recognizer_.setTarget("", memory);
      search_by_label_ = false;
    }
  }
  attempt_iterations_ = 0;
  decided_iterations_ = 0;
  in_attempt_ = true;
}

void SceneTracker::endAttempt(const SceneStep& s, const FeatureMaps& maps, const Memory& memory) {
  in_attempt_ = false;
  const Estimate& est = s.estimate;
  if (activity_ == SceneStep::Activity::kRevisit) {
    SceneEntry* e = nullptr;
    for (SceneEntry& x : entries_)
      if (x.id == attended_) e = &x;
    if (!e) return;  // dropped meanwhile
    // Found at its place: a revisit confirms its entry there; an object that moved is followed by
    // tracking, or found again by the search (whose naming is stricter) where it went.
    bool found = s.decided && est.label == e->label && cellsApart(e->position, est.position, maps) <= scene_.revisit_reach_cells &&
                 shapeFit(est, maps, memory) >= scene_.confirm_fit;
    // Found another instance of its label: not this one.
    for (const SceneEntry& o : entries_)
      if (found && o.id != e->id && o.label == e->label &&
          cellsApart(o.position, est.position, maps) <= scene_.same_place_cells && o.state == EntryState::kTracked)
        found = false;
    // Found on another entry's object (a look-alike of another label): not this one either.
    if (found) {
      const cv::Point2d g = toGrid(est.position, maps);
      const int c = cvRound(g.x), r = cvRound(g.y);
      for (const SceneEntry& o : entries_)
        if (o.id != e->id && o.state == EntryState::kTracked && !o.footprint.empty() && r >= 0 && c >= 0 &&
            r < o.footprint.rows && c < o.footprint.cols && o.footprint(r, c) > scene_.footprint_overlap)
          found = false;
    }
    if (found) {
      confirm(*e, est, maps, memory);
    } else {
      e->last_visit = clock_;
      e->missed = true;
    }
    return;
  }
  // A search for one label that found it where its shape fits well: named top-down, listed at once.
  const bool named = activity_ == SceneStep::Activity::kSearch && s.decided && search_by_label_ &&
                     shapeFit(est, maps, memory) >= scene_.label_search_fit;
  if (activity_ == SceneStep::Activity::kSearch && s.decided && scene_.verify && !named) {
    verify_rounds_ = 0;
    proposal_label_ = est.label;
    proposal_ = est;
    startVerification(est, maps, recognizer_.mask());
    return;
  }
  // A verification that names another object than it was cut for: cut again by its own
  // back-projection and name once more, until the name and the cut agree (at most three rounds).
  if (activity_ == SceneStep::Activity::kVerify && s.decided && est.label != proposal_label_ && ++verify_rounds_ < 3) {
    proposal_label_ = est.label;
    const cv::Mat1b mask = verifier_.mask().clone();
    startVerification(est, maps, mask);
    return;
  }
  // A verification that ends undecided (a round object gives the rotation field no peak) still lists
  // the proposal when its own strongest object is the one proposed, at the proposal's pose.
  // A verification that agrees lists the proposal's pose (the search's precise read-out on the whole
  // input), with the verification's confidence.
  bool listed = false;
  if (s.decided && activity_ == SceneStep::Activity::kVerify && est.label == proposal_.label) {
    Estimate accepted = proposal_;
    accepted.confidence = est.confidence;
    listed = list(accepted, maps, memory);
  } else if (s.decided) {
    listed = list(est, maps, memory);
  } else if (activity_ == SceneStep::Activity::kVerify && est.label == proposal_label_ && verify_rounds_ == 0 &&
             proposal_.label == proposal_label_) {
    Estimate accepted = proposal_;
    accepted.confidence = est.confidence;
    listed = list(accepted, maps, memory);
  }
  fruitless_searches_ = listed ? 0 : fruitless_searches_ + 1;
}

// Lists a decision: the entry of its label at that place is confirmed (a lost one revived), else a new
// entry is made unless the place is another entry's. True when the inventory gained an object.
bool SceneTracker::list(const Estimate& est, const FeatureMaps& maps, const Memory& memory) {
  // A search for one label names its object top-down: it lists only where the view's shape fits the
  // input there, as for a revisit, so that a decision between objects (a round view's search drawn to
  // the best colour nearby) lists nothing. A search for any object is named by its verification.
  if (search_by_label_ && shapeFit(est, maps, memory) < scene_.confirm_fit) return false;
  SceneEntry* same = nullptr;
  double nearest = scene_.same_place_cells;
  for (SceneEntry& e : entries_) {
    if (e.label != est.label) continue;
    const double d = cellsApart(e.position, est.position, maps);
    if (d <= nearest) nearest = d, same = &e;
  }
  // The entry of its label nearest the decision among those `moved` takes for that object, moved.
  auto nearestMoved = [&](auto moved) -> SceneEntry* {
    SceneEntry* found = nullptr;
    double best = 0;
    for (SceneEntry& e : entries_) {
      if (e.label != est.label || !moved(e)) continue;
      const double d = cellsApart(e.position, est.position, maps);
      if (!found || d < best) best = d, found = &e;
    }
    return found;
  };
  // An entry of its label that its last revisit missed, or that is LOST: that object, moved (pushed,
  // or taken away and put down elsewhere).
  if (!same) same = nearestMoved([](const SceneEntry& e) { return e.missed || e.state == EntryState::kLost; });
  // An entry of its label that tracking still holds but whose view no longer fits where it stands:
  // that object, moved farther between two tracking fits than their window reaches (a fast push, or
  // frames far apart). A second instance leaves the first one fitting at its place, and gets an entry
  // of its own.
  if (!same)
    same = nearestMoved([&](const SceneEntry& e) {
      if (e.state != EntryState::kTracked) return false;
      const cv::Mat1f t = templateOf(e.view, e.angle_deg, e.scale, memory);
      return !t.empty() && fitHere(e, t, maps) < scene_.track_fit;
    });
  if (same) {
    const bool revived = same->state == EntryState::kLost;
    confirm(*same, est, maps, memory);
    return revived;
  }
  // On another entry's footprint: that object seen again, under another label.
  const cv::Point2d g = toGrid(est.position, maps);
  const int c = cvRound(g.x), r = cvRound(g.y);
  for (const SceneEntry& e : entries_)
    if (e.state == EntryState::kTracked && !e.footprint.empty() && r >= 0 && c >= 0 && r < e.footprint.rows &&
        c < e.footprint.cols && e.footprint(r, c) > scene_.footprint_overlap)
      return false;
  if (static_cast<int>(entries_.size()) >= scene_.max_entries) return false;
  SceneEntry e;
  e.id = next_id_++;
  e.label = est.label;
  e.instance = freeInstance(est.label);
  e.first_seen = clock_;
  e.found_iterations = attempt_iterations_;
  confirm(e, est, maps, memory);
  entries_.push_back(std::move(e));
  return true;
}

// The input cut to the proposal's place: its back-projection and a disc around it keep their features,
// the rest has none. The cut maps are kept for the verification's iterations.
void SceneTracker::startVerification(const Estimate& proposal, const FeatureMaps& maps, const cv::Mat1b& bp) {
  cv::Mat1b keep(maps.size(), uchar(0));
  if (!bp.empty() && bp.size() == keep.size()) bp.copyTo(keep);
  const cv::Point2d c = maps.toMap(proposal.position);
  const int radius = cvRound(scene_.verify_radius_cells * params_.histograms.grid_step);
  cv::circle(keep, cv::Point(cvRound(c.x), cvRound(c.y)), radius, cv::Scalar(255), cv::FILLED);
  FeatureMaps cut = maskedMaps(maps, keep);
  cut.id = 0;  // not the frame's: the verifier starts from rest on it and keeps it while it runs
  verify_maps_ = std::move(cut);
  verifier_.setShiftBias(cv::Mat1f());
  verifier_.reset();
  activity_ = SceneStep::Activity::kVerify;
  attempt_iterations_ = 0;
  decided_iterations_ = 0;
  in_attempt_ = true;
}

void SceneTracker::updateStates() {
  for (SceneEntry& e : entries_)
    if (e.state == EntryState::kTracked && e.missed && clock_ - e.last_confirmed >= scene_.lost_after)
      e.state = EntryState::kLost;
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(),
                                [&](const SceneEntry& e) {
                                  return e.state == EntryState::kLost && clock_ - e.last_confirmed >= scene_.drop_after;
                                }),
                 entries_.end());
  if (activity_ == SceneStep::Activity::kRevisit && in_attempt_ && !entry(attended_)) in_attempt_ = false;
}

SceneStep SceneTracker::step(const FeatureMaps& maps, const Memory& memory, double dt, double clock_dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw Error("scene step: dt must be a positive number of seconds");
  if (!(clock_dt > 0) || !std::isfinite(clock_dt)) throw Error("scene step: clock_dt must be a positive number of seconds");
  SceneStep s;
  if (memory.empty()) {
    // Nothing learned: nothing can be in the scene.
    entries_.clear();
    in_attempt_ = false;
    clock_ += clock_dt;
    return s;
  }
  if (memory_ != &memory || memory_revision_ != memory.revision()) {
    // Views forgotten or learned: entries whose label is gone go, the others keep their place; the
    // attempt starts again (the target may have gone).
    entries_.erase(std::remove_if(entries_.begin(), entries_.end(),
                                  [&](const SceneEntry& e) {
                                    const auto& v = memory.views();
                                    return std::none_of(v.begin(), v.end(), [&](const View& x) { return x.label == e.label; });
                                  }),
                   entries_.end());
    memory_ = &memory;
    memory_revision_ = memory.revision();
    in_attempt_ = false;
  }
  clock_ += clock_dt;
  track(maps, memory);
  updateStates();
  if (!in_attempt_) startAttempt(memory);

  // The inhibition of return: the trace field fed by every tracked entry's shape, at the shift grid.
  const Grid g = Grid::over(maps.size(), params_.histograms.grid_step);
  const cv::Size grid_size(g.cols, g.rows);
  if (!inhibition_ || inhibition_->size() != grid_size) inhibition_ = std::make_unique<Field>(grid_size, scene_.inhibition);
  cv::Mat1f input(grid_size, 0.0f);
  for (const SceneEntry& e : entries_)
    if (e.state == EntryState::kTracked && e.footprint.size() == grid_size) input = cv::max(input, e.footprint);
  inhibition_->step(input * scene_.inhibition_input, clock_dt);
  bias_ = inhibition_->output() * -scene_.inhibition_strength;
  if (activity_ == SceneStep::Activity::kRevisit) {
    const SceneEntry* e = entry(attended_);
    if (e) {
      // Its own place is not inhibited, and is drawn on.
      if (e->footprint.size() == grid_size) bias_ = bias_.mul(1.0f - e->footprint);
      const cv::Point2d c = toGrid(e->position, maps);
      const double s2 = 2 * scene_.attraction_sigma_cells * scene_.attraction_sigma_cells;
      for (int r = 0; r < g.rows; ++r)
        for (int col = 0; col < g.cols; ++col)
          bias_(r, col) += static_cast<float>(
              scene_.attraction * std::exp(-((col - c.x) * (col - c.x) + (r - c.y) * (r - c.y)) / s2));
    }
  }
  recognizer_.setShiftBias(bias_);

  s.activity = activity_;
  s.attended = attended_;
  const bool verifying = activity_ == SceneStep::Activity::kVerify;
  s.estimate = verifying ? verifier_.step(verify_maps_, memory, dt) : recognizer_.step(maps, memory, dt);
  ++iterations_;
  ++attempt_iterations_;
  const int budget = activity_ == SceneStep::Activity::kRevisit ? scene_.revisit_iterations
                     : verifying                                ? scene_.verify_iterations
                                                                : scene_.search_iterations;
  // A search's decision is taken once it has held for settle_iterations more: the back-projection
  // has then cut the object out of its surround, and the pattern neurons have compared that alone.
  if (s.estimate.decided) ++decided_iterations_;
  else decided_iterations_ = 0;
  const bool settled = s.estimate.decided &&
                       (activity_ != SceneStep::Activity::kSearch || decided_iterations_ > scene_.settle_iterations);
  if (settled || attempt_iterations_ >= budget + (decided_iterations_ > 0 ? scene_.settle_iterations : 0)) {
    s.decided = s.estimate.decided;
    const std::size_t before = entries_.size();
    std::vector<int> confirmations;
    for (const SceneEntry& e : entries_) confirmations.push_back(e.confirmations);
    endAttempt(s, maps, memory);
    if (entries_.size() > before) s.created = entries_.back().id;
    for (std::size_t k = 0; k < before && k < entries_.size(); ++k)
      if (entries_[k].confirmations != confirmations[k]) s.confirmed = entries_[k].id;
  }
  return s;
}

}  // namespace neurodyn
