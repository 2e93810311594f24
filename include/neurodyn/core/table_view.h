// neurodyn: the table-rectified view. A top-down picture of the table plane at a fixed metric scale,
// made from the camera image by one homography: there a turn of an object on the table is a turn in
// the picture, its size does not change with its distance, and a pixel is a table position.
//
// ROS-free geometry (OpenCV, Eigen). Conventions:
// - The table frame: the plane z = 0 is the table, z up (the ROS edge subtracts table_z from tf's
//   workspace frame).
// - The camera: a distortion-free pinhole K (camera_info's rectified P, or K with D = 0); its optical
//   frame (z forward, x right, y down) has the pose table_T_camera; pixel (0, 0) is the centre of the
//   top-left pixel (image_geometry's convention).
// - The view: width x height pixels of metres_per_pixel; its centre is the table point on the
//   camera's optical axis (the view follows the gaze); `up` is the table direction that points up in
//   the view, its right is `up` turned clockwise seen from above. So the view, as displayed, is the
//   table seen from above: an angle counter-clockwise as displayed is counter-clockwise about z.
#pragma once
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace neurodyn {

struct TableViewParams {
  double metres_per_pixel = 0.002;  ///< [m/px] of the view
  double width_m = 0.96;            ///< extent of the view across [m] (480 px at 2 mm)
  double height_m = 0.72;           ///< extent of the view up and down [m] (360 px at 2 mm)
};

/// Throws neurodyn::Error naming the first bad field.
void validate(const TableViewParams& p);

class TableView {
public:
  /// The view for a camera with intrinsics K (3 x 3) at table_T_camera; `up` is a table direction
  /// (x, y; normalised here). Throws neurodyn::Error when the parameters or K are bad, the camera is
  /// not above the table, `up` is (near) zero, or the optical axis does not meet the table ahead.
  static TableView make(const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera, Eigen::Vector2d up,
                        const TableViewParams& params = TableViewParams());
  /// The same with the view's centre at a given table point [m] instead of the optical axis' (which
  /// then need not meet the table: gaze() is NaN).
  static TableView make(const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera, Eigen::Vector2d up,
                        const TableViewParams& params, const Eigen::Vector2d& centre);
  /// The table point on the optical axis [m]: where make() centres the view.
  const Eigen::Vector2d& gaze() const { return gaze_; }
  const Eigen::Vector2d& centre() const { return centre_; }

  cv::Size size() const { return size_; }
  double metresPerPixel() const { return mpp_; }
  /// Homographies between view pixels and camera pixels (each the inverse of the other).
  const cv::Matx33d& viewToCamera() const { return view_to_camera_; }
  const cv::Matx33d& cameraToView() const { return camera_to_view_; }
  const Eigen::Isometry3d& tableTCamera() const { return table_T_camera_; }

  /// The view of a camera image (any type warpPerspective takes): bilinear, black outside the camera's
  /// picture. `out` is reused when it has the right size and type.
  void warp(const cv::Mat& camera_image, cv::Mat& out, int interpolation = 1 /* cv::INTER_LINEAR */) const;
  cv::Mat warp(const cv::Mat& camera_image, int interpolation = 1) const;
  /// Which view pixels the camera sees (255) and which lie outside its picture (0): TableWarper::seen.
  cv::Mat1b coverage(cv::Size camera_size) const;

  /// The camera pixel of a view pixel (the table point's projection).
  cv::Point2d toCamera(cv::Point2d view_px) const;
  /// The view pixel of the table point seen at a camera pixel; nothing when its ray does not meet the
  /// table ahead of the camera.
  std::optional<cv::Point2d> toView(cv::Point2d camera_px) const;
  /// The table point [m] (x, y of the table frame) of a view pixel, and back.
  Eigen::Vector2d toTable(cv::Point2d view_px) const;
  cv::Point2d fromTable(const Eigen::Vector2d& table_xy) const;
  /// The table yaw [rad] (about z, from the table's x axis) of the view direction at angle_deg
  /// (counter-clockwise as displayed, 0 = the view's x axis).
  double yaw(double angle_deg) const;

  /// Where on the table lies the foot of the point at height_m above the table that is seen at view
  /// pixel view_px: the point of the viewing ray at that height, dropped to the table [m]. A height
  /// that is not finite (unknown) gives the table point itself.
  Eigen::Vector2d footAt(cv::Point2d view_px, double height_m) const;
  /// The height [m] at which the viewing ray of view pixel view_px passes nearest over the table point
  /// foot_xy (the inverse of footAt); NaN when the ray is (near) vertical there.
  double heightOver(cv::Point2d view_px, const Eigen::Vector2d& foot_xy) const;

private:
  cv::Size size_;
  double mpp_ = 0;
  Eigen::Vector2d centre_, gaze_, up_, right_;
  Eigen::Isometry3d table_T_camera_;
  cv::Matx33d view_to_camera_, camera_to_view_;
};

/// Warps camera images into table views (bilinear, black outside the camera's picture), keeping the
/// pixel maps of the last homography: while the camera stands still a frame costs one remap; when
/// the homography changes, its maps are made again (exactly, per pixel, in fixed point as
/// warpPerspective's). Not thread-safe: one per image stream.
class TableWarper {
public:
  void warp(const TableView& view, const cv::Mat& camera_image, cv::Mat& out);
  /// How many times the maps were made (for tests and benchmarks).
  long mapsMade() const { return maps_made_; }
  /// Which pixels of the last view the camera saw (255: all four camera pixels of its bilinear
  /// sample lie in the picture) and which lie beyond it (0, black in the view); made with the maps.
  const cv::Mat1b& seen() const { return seen_; }

private:
  cv::Matx33d H_;
  cv::Size size_, source_;
  cv::Mat map1_, map2_;
  cv::Mat1b seen_;
  long maps_made_ = 0;
};

/// An object's place from a registered depth image.
struct DepthPoint {
  bool valid = false;
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();  ///< the object's foot on the table [m, table frame]
  double top_m = 0;                                ///< its highest point above the table [m] (robust)
  int points = 0;                                  ///< depth pixels it was made from
  double radius_m = 0;                             ///< half its larger extent on the table [m]
  /// The direction of its points' larger spread on the table (principal axis, modulo half a turn)
  /// [rad, table frame]: an elongated object's long axis; meaningless for a disc.
  double axis_rad = 0;
  std::vector<Eigen::Vector2d> table_points;  ///< its pixels' table points [m] (with keep_points)
  std::vector<double> table_heights;          ///< their heights above the table [m] (with keep_points)
};

struct DepthPointParams {
  double min_height_m = 0.005;  ///< a depth pixel at least this far above the table is on an object [m]
  double quantile = 0.02;       ///< the object's extent runs from this quantile to 1 - quantile
  int min_points = 20;          ///< fewer object pixels than this: no point
  /// Only pixels whose table point lies within within_m of `near` count (another object touching
  /// this one stays out); infinite: all.
  double within_m = std::numeric_limits<double>::infinity();
  Eigen::Vector2d near = Eigen::Vector2d::Zero();
  /// The object's own long axis on the table (unit, from its recognised yaw); not finite: the extent
  /// is taken along and across the viewing direction instead.
  Eigen::Vector2d axis = Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0.0);
  /// The quantile of the extent along `axis` (an object narrowing towards one end, a cone or a
  /// bottle's neck, has few pixels there: the general quantile would cut its end off), and of a
  /// disc's extent both ways (its rim has few pixels).
  double axis_quantile = 0.002;
  /// The footprint is a disc (a ball, an upright can: any turn alike): its far side is hidden under
  /// its own top, so the foot is the near edge along the viewing direction plus half the width across.
  bool round = false;
  bool keep_points = false;  ///< return the pixels' table points (DepthPoint::table_points)
};

/// The object seen at camera pixel `seed` in a depth image registered to the camera (CV_32F metres
/// or CV_16U millimetres along the optical axis; 0 or NaN: no depth): the pixels above the table that
/// are connected to the seed (the one nearest it within `search_px` when the seed itself is not),
/// restricted to `region` (CV_8U of the depth's size, non-zero = allowed; empty = everywhere), are
/// carried onto the table. The foot is the middle of their extent along and across the viewing
/// direction (quantiles, so that a few stray pixels do not move it); the visible half of an object
/// still spans its whole footprint from above, where the median would be drawn towards the camera.
DepthPoint depthPoint(const cv::Mat& depth, const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera,
                      cv::Point2d seed, const cv::Mat& region = cv::Mat(), int search_px = 8,
                      const DepthPointParams& params = DepthPointParams());

/// The object's footprint seen from above: a side x side picture (CV_32F, 1 where its depth points lie
/// on the table, 0 elsewhere, the holes inside its outline filled) centred on `centre`, cells
/// `metres_per_cell` apart, x to the right along the table's x, y up along the table's y. Its
/// outline does not depend on where the camera stands (the visible wall of an upright can falls
/// onto its rim); a feature off its body, a mug's handle, shows in it at its true turn.
cv::Mat1f footprintPicture(const std::vector<Eigen::Vector2d>& table_points, const Eigen::Vector2d& centre,
                           double metres_per_cell = 0.003, int side = 111);

/// How two footprint pictures agree turned: scores[k] is the normalised correlation (-1..1) of the
/// parts of `learned` and `seen` that are not alike at every turn about their centres (each picture
/// less its mean over every ring: a mug's handle, a box's corners), `learned` turned
/// counter-clockwise by k * step_deg, k = 0 .. 360 / step_deg - 1.
std::vector<double> footprintTurnScores(const cv::Mat1f& learned, const cv::Mat1f& seen, double step_deg = 3.0);

/// The object's turn since it was learned [rad], given the recogniser's `recognised_rad`: that one,
/// unless the footprints fit better by more than `margin` (correlation) at a turn farther than
/// `window_deg` from it; then that turn. A turn-symmetric body whose picture turns with the viewing
/// direction (a mug) gets its turn from its handle this way. A footprint alike at half a turn (its
/// own correlation there above 0.5: a box's) is never turned to near the recognised turn's twin: it
/// keeps the recogniser's choice between the two. A seen footprint whose area differs from the
/// learned one's by more than a quarter (a neighbour touching the object, part of it hidden) keeps
/// the recognised turn too.
double chooseTurn(const cv::Mat1f& learned, const cv::Mat1f& seen, double recognised_rad, double margin = 0.2,
                  double window_deg = 15.0, double step_deg = 3.0);

/// The object's heights seen from above, on footprintPicture's cells: the highest of its points in
/// each cell [m], the gaps inside its outline closed from their neighbours, 0 off the object.
cv::Mat1f heightPicture(const std::vector<Eigen::Vector2d>& table_points, const std::vector<double>& heights,
                        const Eigen::Vector2d& centre, double metres_per_cell = 0.003, int side = 111);

/// What a depth image shows of the table around `centre`, on the cells of heightPicture (side x side,
/// cells metres_per_cell apart, x along the table's x, y up along the table's y): the highest point
/// seen in each cell [m above the table]; 0 where only the table is seen (below min_height_m); -1
/// where nothing is seen (outside the picture, in an object's shadow). Only the pixels that can see
/// the picture's square up to max_height_m above the table are read.
cv::Mat1f seenHeights(const cv::Mat& depth, const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera,
                      const Eigen::Vector2d& centre, double metres_per_cell, int side, double min_height_m = 0.005,
                      double max_height_m = 0.6);

/// A learned object's heights laid onto what is seen, at one turn.
struct FootprintFit {
  double turn_rad = 0;                               ///< the learned picture's turn (counter-clockwise)
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  ///< its centre from the seen picture's centre [m]
  /// Mean square height difference over the object and a ring of table around it [m^2]; a cell not
  /// seen counts as a quarter of the object's top height squared.
  double cost = std::numeric_limits<double>::infinity();
};

/// Where and at which of `turns_rad` the learned heights (heightPicture) fit what is seen
/// (seenHeights, larger than the learned picture: the search reaches half the difference of their
/// sides each way). One fit per turn, in the order of turns_rad, each at its best offset (refined
/// between cells). A neighbour touching the object does not draw the fit, as the mean of the points
/// does: its heights are not the object's, and off the object the fit expects the table.
std::vector<FootprintFit> fitFootprint(const cv::Mat1f& learned_heights, const cv::Mat1f& seen_heights,
                                       const std::vector<double>& turns_rad, double metres_per_cell);

struct FootprintPlaceParams {
  double metres_per_cell = 0.003;  ///< the learned height picture's cells (heightPicture's default) [m]
  double reach_m = 0.045;          ///< how far from the prior foot the fit searches, each way [m]
  double window_deg = 0.0;         ///< the turns searched around the recognised one, each way [deg]
  double step_deg = 3.0;           ///< between them [deg]
  /// Another turn of the recognised one, tried every other_turns_deg around the circle (a box's long
  /// side for its short one, a bottle's neck for its bottom, a body read turned by how it leans from
  /// the camera): a quarter turn is taken when its fit costs less than (1 - margin) times the best
  /// near the recognised turn, a turn between the quarter turns when it costs less than (1 - margin)
  /// times the best of those. 90: the quarter turns only; 360: none [deg].
  double other_turns_deg = 10.0;
  /// Where there are more other turns than coarse_keep, each is fitted first on pictures
  /// coarse_factor times coarser (cells coarse_factor times larger), and only the coarse_keep that fit
  /// best there are fitted at the full resolution. coarse_factor 1 or coarse_keep 0: every other turn
  /// at the full resolution.
  int coarse_factor = 3;
  int coarse_keep = 2;
  double margin = 0.3;
  /// The object's region reaches this far beyond its placed learned footprint [m]: the parts of it
  /// hidden in the learned view but seen now (another turn shows another side).
  double region_margin_m = 0.009;
  /// The step of the fine turn search around the turn taken [deg]; 0: none. The recogniser's turn
  /// of an object whose look is not alike at half a turn, while its footprint is (a book), may settle
  /// a few degrees off between its two twins; its outline on the table says where it lies.
  double fine_deg = 2.0;
  /// Where the best fit within reach_m still costs more than far_cost times the object's top squared
  /// (the object is not where it was put: of two touching objects one was named and the other's
  /// place taken), the fit searches again out to far_reach_m each way and moves there where that
  /// fits clearly better (margin). far_reach_m not above reach_m: no such search [m].
  double far_reach_m = 0.12;
  double far_cost = 0.05;
};

/// Throws neurodyn::Error naming the first bad field.
void validate(const FootprintPlaceParams& p);

/// The object's place from depth by its learned heights: the learned height picture fitted to what
/// the depth image shows around `prior` (the foot without depth), at the recognised turn and near it,
/// and at the other turns (every other_turns_deg) that the object's turn symmetry (n: alike modulo
/// 360 / n; 0: any turn; 1: none) does not make alike; where nothing within reach_m fits, out to
/// far_reach_m. Invalid when nothing could be fitted (no learned heights).
struct FootprintPlace {
  bool valid = false;
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();  ///< [m, table frame]
  /// The object's turn since it was learned: the recognised one or another turn tried, refined on
  /// the footprint's outline where the fit has a clear best within two fine_deg steps of it.
  double turn_rad = 0;
  bool turned = false;   ///< another turn than the recognised one
  bool refined = false;  ///< refined on the footprint (else as recognised, or the other turn taken)
  double cost = 0;       ///< FootprintFit::cost of the fit taken [m^2]
  double top_m = 0;      ///< the learned heights' top, by which cost is judged [m]
  bool far = false;      ///< placed by the search out to far_reach_m
  /// The depth image's pixels that lie on the placed object or the table ring around it (255; depth's
  /// size): the `region` for depthPoint, which leaves a touching neighbour out. At the fit's turn: a
  /// turn read from the footprint afterwards (a mug's handle) needs the points without it.
  cv::Mat1b region;
};
FootprintPlace placeByFootprint(const cv::Mat1f& learned_heights, const cv::Mat& depth, const cv::Matx33d& K,
                                const Eigen::Isometry3d& table_T_camera, const Eigen::Vector2d& prior,
                                double recognised_turn_rad, int symmetry,
                                const FootprintPlaceParams& params = FootprintPlaceParams());

/// A depth image as CV_32F metres: CV_32F is taken as metres, CV_16U as millimetres (0 stays 0).
/// Throws neurodyn::Error for another type.
cv::Mat1f depthMetres(const cv::Mat& depth);

/// What a view learned with depth knows of its object on the table (learnFootprint), for depthPose.
struct LearnedFootprint {
  bool valid = false;                              ///< its depth pixels were found
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();  ///< its foot when learned [m, table frame]
  double radius_m = std::numeric_limits<double>::quiet_NaN();  ///< DepthPoint::radius_m
  double top_m = 0;                                ///< its highest point above the table [m]
  int points = 0;                                  ///< depth pixels on it
  /// The learned view's yaw on the table (its angle 0) [rad]; not finite: unknown, and then the
  /// pictures below are empty.
  double yaw_rad = std::numeric_limits<double>::quiet_NaN();
  double axis_offset_rad = 0;  ///< its long axis (the principal axis of its points) less yaw_rad
  cv::Mat1f picture;           ///< footprintPicture of its points about the foot
  cv::Mat1f heights;           ///< heightPicture of its points about the foot
  double metres_per_cell = 0.003;  ///< the pictures' cells [m]
  /// The heights completed by the object's turn symmetry (the highest of `heights` turned by every
  /// turn that leaves the object alike; for one alike at any turn, every few degrees): what the
  /// learning camera could not see of it, taken from the side it saw. The solid whose silhouette
  /// places the object without depth.
  cv::Mat1f solid;
  /// Where the learned pixel's ray met the table, less the middle of the solid's silhouette then
  /// (silhouetteMiddle, in the camera image where middle_in_camera, else on the table), in the frame
  /// of the view from below the learning camera to the foot (x along it) [m]; not finite: unknown.
  Eigen::Vector2d middle_offset = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  bool middle_in_camera = false;
  /// The direction on the table from below the learning camera to the foot [rad, table frame].
  double view_azimuth_rad = std::numeric_limits<double>::quiet_NaN();
  /// How far from the foot without depth its depth pixels may lie: 1.5 times its radius and 1 cm;
  /// `otherwise_m` where no radius was learned [m].
  double reach(double otherwise_m) const {
    return valid && std::isfinite(radius_m) ? 1.5 * radius_m + 0.01 : otherwise_m;
  }
};

/// The object at camera pixel `camera_px` of a depth image, learned: its foot along and across its
/// long axis (the principal axis of its points; a disc's, symmetry 0, for any turn alike), and where
/// `learned_yaw_rad` is finite its footprint and heights from above, its solid, its axis's turn from
/// that yaw, and the offset of camera_px from the solid's silhouette's middle (in the camera image
/// where middle_in_camera: the recogniser sees the camera image, not the table view).
LearnedFootprint learnFootprint(const cv::Mat& depth, const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera,
                                cv::Point2d camera_px, double learned_yaw_rad, int symmetry,
                                bool middle_in_camera = false);

/// The middle of an object's silhouette [m, table frame]: what its heights picture (heightPicture's
/// cells, metres_per_cell apart about the foot, turned by turn_rad about it) covers when seen from the
/// camera at table_T_camera, each column from its foot on the table to its top, projected along the
/// rays onto the table: the object as the table view shows it. `in_camera`: the middle of the same
/// silhouette in the camera image (K), as the table point that pixel sees (the camera image shows
/// the nearer part of it larger). NaN where the picture holds nothing or a top is not below the
/// camera.
Eigen::Vector2d silhouetteMiddle(const cv::Mat1f& heights, double metres_per_cell, const Eigen::Vector2d& foot,
                                 double turn_rad, const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera,
                                 bool in_camera);

/// The foot [m, table frame] of a learned object seen without depth: where its learned solid,
/// turned by turn_rad since it was learned and seen from the camera at table_T_camera, puts its
/// silhouette's middle (in the picture it was learned in: LearnedFootprint::middle_in_camera) plus the
/// learned middle_offset at `seen_xy`, the table point of the recognised pixel's ray. A tall object
/// leans away from the camera by more the farther it stands from below the camera, and its
/// silhouette's middle moves up the object with it: no single height of the learned pixel's ray
/// holds at every place. Without a turn (an object alike at any turn) the solid turns as the view
/// did since it was learned. The offset turns as the view did: it is what the silhouette misses of
/// where the recogniser centres the object, seen from the camera. `start`: where the search begins
/// (the last frame's foot, say; default the seen point less the offset). NaN (both) where nothing was
/// learned with heights and a middle offset, or the silhouette is unbounded.
Eigen::Vector2d footFromSilhouette(const LearnedFootprint& learned, const cv::Matx33d& K,
                                   const Eigen::Isometry3d& table_T_camera, const Eigen::Vector2d& seen_xy,
                                   std::optional<double> turn_rad,
                                   const std::optional<Eigen::Vector2d>& start = std::nullopt);

/// How depthPose takes the pose (the defaults: as the recogniser does; the others measure what each
/// step brings, table_pose_eval).
struct DepthPoseOptions {
  bool fit_heights = true;          ///< the learned heights' fit picks the object's pixels (placeByFootprint)
  bool along_object = true;         ///< the foot along and across the object's axis (false: the viewing ray's)
  bool turn_from_footprint = true;  ///< the turn from the footprint seen from above where it fits clearly better
  FootprintPlaceParams footprint;   ///< the learned heights' fit
};
struct DepthPose {
  bool valid = false;
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();  ///< [m, table frame]
  double yaw_rad = 0;            ///< the recognised yaw, or the one depth gave
  bool turn_from_depth = false;  ///< yaw_rad is not the recognised one
  /// The learned heights' fit taken, as a share of the object's top squared (NaN: no fit), and
  /// whether it moved the object beyond the near search (FootprintPlaceParams::far_reach_m).
  double fit_cost = std::numeric_limits<double>::quiet_NaN();
  bool moved_far = false;
  /// The object's camera pixel: the recognised one, or where the search beside the estimate moved
  /// the object, its foot at half its height (the named object's own pixel, for what looks at it).
  cv::Point2d camera_px;
};

/// An object's pose on the table from depth, as the recogniser's edge takes it: the object recognised
/// at camera pixel `camera_px` with yaw `yaw_rad` on the table, its foot without depth at `near`
/// (the ray at its learned height). Its depth pixels are those connected to the pixel within
/// LearnedFootprint::reach of `near` (`within_m` where nothing was learned), and of them, where the view was learned with depth (`learned`, may be null),
/// those the learned heights' fit places on the object (a touching neighbour's are not), which may
/// also turn the yaw to another turn that fits clearly better, and where nothing near `near` fits,
/// move the object to where it fits beside it (FootprintPlaceParams::far_reach_m: its pixels are
/// then those connected to that place; likewise where the pixel sees no object, the bare table
/// between two, those connected to where the fit placed it near); the turn of the footprint seen from
/// above where it fits the learned one clearly better (a mug's handle). The foot is the middle of
/// their extent along and across the object's axis. Invalid where depth shows no object there.
DepthPose depthPose(const cv::Mat& depth, const cv::Matx33d& K, const Eigen::Isometry3d& table_T_camera,
                    cv::Point2d camera_px, const Eigen::Vector2d& near, double within_m, double yaw_rad,
                    int symmetry, const LearnedFootprint* learned, const DepthPoseOptions& options = DepthPoseOptions());

}  // namespace neurodyn
