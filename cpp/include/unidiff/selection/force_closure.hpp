#pragma once
// Grasp quality from contacts: the antipodal test (Nguyen) and the
// Ferrari-Canny epsilon metric (convex hull of the contact wrenches, qhull).
// The same code labels the training grasps and filters the runtime's pairs.
#include <vector>

#include <Eigen/Core>

namespace unidiff {

struct Contact {
  Eigen::Vector3d point;   ///< m, any frame (the same for all contacts of a grasp)
  Eigen::Vector3d normal;  ///< unit, pointing INTO the object: the direction the finger pushes
};

struct ForceClosureConfig {
  double friction = 0.5;   ///< Coulomb friction coefficient mu at the pads
  int cone_edges = 8;      ///< edges of the linearised friction cone
  double min_epsilon = 1e-3;  ///< force closure when epsilon exceeds this (wrench units, see ferrariCannyEpsilon)
};

/// Nguyen's antipodal test for two contacts: the line joining them lies
/// within both friction cones (angle to each inward normal <= atan(mu)).
bool antipodal(const Contact& a, const Contact& b, double friction);

/// Largest angle (rad) between the contact line and an inward normal; the
/// pair is antipodal for every mu >= tan(angle).
double antipodalAngle(const Contact& a, const Contact& b);

/// Ferrari-Canny epsilon: the radius of the largest ball around the origin
/// inside the convex hull of the contact wrenches. Each contact contributes
/// `cone_edges` unit-normal-force cone edges f_k = n + mu (cos t_k u + sin t_k v)
/// as wrenches [f_k; s (p - centre) x f_k], s = 1 / `characteristic_length` (m).
/// Returns 0 when the origin is not strictly inside (not in force closure,
/// which includes any wrench set of rank < 6, e.g. two point contacts).
double ferrariCannyEpsilon(const std::vector<Contact>& contacts, const Eigen::Vector3d& centre, double friction,
                           int cone_edges, double characteristic_length);

}  // namespace unidiff
