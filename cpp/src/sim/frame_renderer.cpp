#include "unidiff/sim/frame_renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>

#include "unidiff/sim/bullet_conversions.hpp"

namespace unidiff {

namespace {

struct Triangle {
  std::array<Eigen::Vector3d, 3> p;  ///< camera frame
  Eigen::Vector3d colour;            ///< RGB 0..255
};

class Painter {
 public:
  explicit Painter(const Camera& camera)
      : camera_(camera), T_camera_base_(camera.T_base_camera.inverse()), image_(camera.height, camera.width, cv::Vec3b(235, 235, 235)) {}

  void addTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& rgb) {
    triangles_.push_back({{T_camera_base_ * a, T_camera_base_ * b, T_camera_base_ * c}, rgb});
  }

  /// Fills the triangles far to near, each shaded by how squarely it faces the optical axis.
  void paintTriangles() {
    std::sort(triangles_.begin(), triangles_.end(), [](const Triangle& x, const Triangle& y) {
      return x.p[0].z() + x.p[1].z() + x.p[2].z() > y.p[0].z() + y.p[1].z() + y.p[2].z();
    });
    for (const Triangle& t : triangles_) {
      std::array<cv::Point, 3> px;
      bool visible = true;
      for (int k = 0; k < 3; ++k) {
        const auto uv = pixel(t.p[static_cast<std::size_t>(k)]);
        if (!uv) visible = false;
        else px[static_cast<std::size_t>(k)] = *uv;
      }
      if (!visible) continue;
      const Eigen::Vector3d n = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]);
      // A headlight along the optical axis: one light direction for the whole
      // image, so that the halves of a flat face shade alike.
      const double lambert = n.norm() > 0 ? std::abs(n.normalized().z()) : 0;
      const Eigen::Vector3d c = t.colour * (0.35 + 0.65 * lambert);
      cv::fillConvexPoly(image_, px.data(), 3, cv::Scalar(c.z(), c.y(), c.x()), cv::LINE_AA);
    }
    triangles_.clear();
  }

  void line(const Eigen::Vector3d& a_base, const Eigen::Vector3d& b_base, const cv::Scalar& bgr) {
    const auto a = pixel(T_camera_base_ * a_base), b = pixel(T_camera_base_ * b_base);
    if (a && b) cv::line(image_, *a, *b, bgr, 1, cv::LINE_AA);
  }

  cv::Mat3b& image() { return image_; }

 private:
  std::optional<cv::Point> pixel(const Eigen::Vector3d& p_camera) const {
    const auto uv = camera_.project(p_camera);
    if (!uv) return std::nullopt;
    return cv::Point(static_cast<int>(std::lround(uv->x())), static_cast<int>(std::lround(uv->y())));
  }

  const Camera& camera_;
  Isometry3 T_camera_base_;
  cv::Mat3b image_;
  std::vector<Triangle> triangles_;
};

/// Corner k of a box of half extents h: +x for bit 0, +y for bit 1, +z for bit 2.
Eigen::Vector3d corner(const Eigen::Vector3d& h, int k) {
  return {k & 1 ? h.x() : -h.x(), k & 2 ? h.y() : -h.y(), k & 4 ? h.z() : -h.z()};
}

void drawShape(Painter& painter, const btCollisionShape& shape, const Isometry3& T_base_shape, const cv::Scalar& bgr) {
  if (const auto* compound = dynamic_cast<const btCompoundShape*>(&shape)) {
    for (int i = 0; i < compound->getNumChildShapes(); ++i) {
      drawShape(painter, *compound->getChildShape(i), T_base_shape * toEigen(compound->getChildTransform(i)), bgr);
    }
  } else if (const auto* box = dynamic_cast<const btBoxShape*>(&shape)) {
    const Eigen::Vector3d h = toEigen(box->getHalfExtentsWithMargin());
    for (int k = 0; k < 8; ++k) {
      for (int bit = 1; bit < 8; bit <<= 1) {
        if (!(k & bit)) painter.line(T_base_shape * corner(h, k), T_base_shape * corner(h, k | bit), bgr);
      }
    }
  } else if (const auto* cyl = dynamic_cast<const btCylinderShape*>(&shape)) {
    // Drawn along its own up axis: two rims and four generators.
    const int up = cyl->getUpAxis();
    const Eigen::Vector3d h = toEigen(cyl->getHalfExtentsWithMargin());
    const double r = h[(up + 1) % 3], half = h[up];
    constexpr int kSegments = 16;
    auto rim = [&](int i, double z) {
      const double a = 2 * M_PI * i / kSegments;
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      p[(up + 1) % 3] = r * std::cos(a);
      p[(up + 2) % 3] = r * std::sin(a);
      p[up] = z;
      return T_base_shape * p;
    };
    for (int i = 0; i < kSegments; ++i) {
      for (const double z : {-half, half}) painter.line(rim(i, z), rim(i + 1, z), bgr);
      if (i % (kSegments / 4) == 0) painter.line(rim(i, -half), rim(i, half), bgr);
    }
  }
}

}  // namespace

cv::Mat3b renderFrame(const GraspSimulation& sim) {
  const SceneTruth& scene = sim.scene();
  Painter painter(scene.camera);

  const TableTruth& t = scene.table;
  const Eigen::Vector3d c(t.centre_xy.x(), t.centre_xy.y(), t.top_z);
  const Eigen::Vector3d hx(t.size_xy.x() / 2, 0, 0), hy(0, t.size_xy.y() / 2, 0);
  const Eigen::Vector3d wood(150, 120, 90);
  painter.addTriangle(c - hx - hy, c + hx - hy, c + hx + hy, wood);
  painter.addTriangle(c - hx - hy, c + hx + hy, c - hx + hy, wood);
  painter.paintTriangles();  // the table lies under everything

  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const ObjectTruth& o = scene.objects[i];
    const Isometry3 T = sim.bodies().T_world_mesh(i);
    for (Eigen::Index f = 0; f < o.mesh.triangles.rows(); ++f) {
      painter.addTriangle(T * Eigen::Vector3d(o.mesh.vertices.row(o.mesh.triangles(f, 0)).transpose()),
                          T * Eigen::Vector3d(o.mesh.vertices.row(o.mesh.triangles(f, 1)).transpose()),
                          T * Eigen::Vector3d(o.mesh.vertices.row(o.mesh.triangles(f, 2)).transpose()), o.colour);
    }
  }
  painter.paintTriangles();

  for (const btCollisionObject* link : sim.baxter().colliders()) {
    drawShape(painter, *link->getCollisionShape(), toEigen(link->getWorldTransform()), cv::Scalar(40, 40, 200));
  }
  char text[64];
  std::snprintf(text, sizeof text, "t = %.2f s", sim.world().time());
  cv::putText(painter.image(), text, cv::Point(20, 40), cv::FONT_HERSHEY_SIMPLEX, 1.0, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  return painter.image();
}

}  // namespace unidiff
