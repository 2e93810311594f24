// neurodyn core: turn symmetry of an object about its centre, for comparing angles.
//
// An object of turn-symmetry order n looks the same turned by 360 / n degrees: order 1 is no symmetry
// (a mug with its handle), 2 a half turn (a box or a can lying on the table), 4 a quarter turn (a
// square box seen from above); order 0 means every angle alike (a ball, an upright can). Two angles of
// such an object are one pose when they differ by a multiple of 360 / n.
#pragma once

namespace neurodyn {

/// The largest order accepted (manifests, memory files): a turn of one degree.
constexpr int kMaxSymmetryOrder = 360;

/// Throws neurodyn::Error unless 0 <= order <= kMaxSymmetryOrder.
void checkSymmetryOrder(int order);

/// The angle equivalent to `angle_deg` under the symmetry that lies nearest to `reference_deg`, in
/// (reference - 180 / n, reference + 180 / n] [deg]; `reference_deg` itself for order 0. For order 1
/// it is `angle_deg` moved by whole turns, so the result is always within 180 degrees of the reference.
/// Throws neurodyn::Error for an order outside 0..kMaxSymmetryOrder.
double nearestEquivalentAngle(double angle_deg, double reference_deg, int order);

/// The angle between two poses of an object of the given order [deg], in [0, 180 / n]; 0 for order 0.
/// Order 1 gives |wrapDegrees(a - b)|. Throws neurodyn::Error for an order outside 0..kMaxSymmetryOrder.
double symmetricAngleError(double a_deg, double b_deg, int order);

}  // namespace neurodyn
