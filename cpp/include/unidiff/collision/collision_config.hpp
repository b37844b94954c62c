#pragma once
// Tunables of the collision checks (selection stage, ground-truth CFR, dual arm).
namespace unidiff {

struct CollisionConfig {
  /// m; each scene point is a sphere of this radius. 0 = exact points (a point
  /// collides when it lies inside or on a gripper box). A few mm turns a
  /// sparse or voxelised cloud into a surface with a safety margin.
  double point_radius = 0.0;
  /// points; a pose with at most this many distinct scene points inside the
  /// gripper still counts as free (tolerance for sensor noise, flying
  /// pixels). 0 = strict.
  int allowed_points = 0;
  /// m; two grippers (dual arm) closer than this count as colliding. 0 = only
  /// touching or overlapping boxes collide.
  double dual_clearance = 0.0;
  /// m; candidates are checked along their approach from the pre-grasp at
  /// this spacing (CloudCollider::collidesOnApproach); 0 = at the grasp only.
  double approach_step = 0.005;

  /// Throws InputError naming the field when a value is negative or not finite.
  void validate() const;
};

}  // namespace unidiff
