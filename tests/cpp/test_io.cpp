// Reading the scene, masks and task; writing results atomically.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <pcl/io/ply_io.h>

#include "support/box_scene.hpp"
#include "support/support.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/common/transform.hpp"
#include "unidiff/io/mask.hpp"
#include "unidiff/io/png.hpp"
#include "unidiff/io/result.hpp"
#include "unidiff/io/scene_cloud.hpp"
#include "unidiff/io/task.hpp"

using namespace unidiff;
using namespace unidiff::test;

namespace {
Cloud smallOrganized() {
  Cloud c(4, 3);
  for (std::uint32_t v = 0; v < 3; ++v) {
    for (std::uint32_t u = 0; u < 4; ++u) c(u, v) = pcl::PointXYZ(0.01f * static_cast<float>(u), 0.02f * static_cast<float>(v), 0.5f);
  }
  c(1, 1).z = std::numeric_limits<float>::quiet_NaN();
  c(2, 1) = pcl::PointXYZ(0, 0, 0);  // zero = no return
  c.is_dense = false;
  return c;
}
}  // namespace

TEST(SceneCloud, BinaryAndAsciiOrganizedPlyKeepWidthHeightAndMarkInvalidAsNaN) {
  TempDir dir;
  const Cloud c = smallOrganized();
  pcl::io::savePLYFileBinary((dir / "b.ply").string(), c);
  pcl::io::savePLYFileASCII((dir / "a.ply").string(), c);
  for (const char* name : {"b.ply", "a.ply"}) {
    const SceneScan s = readSceneCloud(dir / name);
    EXPECT_EQ(s.cloud.width, 4u) << name;
    EXPECT_EQ(s.cloud.height, 3u) << name;
    EXPECT_TRUE(std::isnan(s.cloud(1, 1).z));
    EXPECT_TRUE(std::isnan(s.cloud(2, 1).z));
    EXPECT_FLOAT_EQ(s.cloud(3, 2).x, 0.03f);
    EXPECT_EQ(countValid(s.cloud), 10u);
  }
}

TEST(SceneCloud, UnorganizedPlyHasHeightOne) {
  TempDir dir;
  Cloud c;
  for (int i = 0; i < 50; ++i) c.push_back(pcl::PointXYZ(0.001f * static_cast<float>(i), 0, 0.6f));
  pcl::io::savePLYFileBinary((dir / "u.ply").string(), c);
  const SceneScan s = readSceneCloud(dir / "u.ply");
  EXPECT_EQ(s.cloud.height, 1u);
  EXPECT_EQ(s.cloud.size(), 50u);
  EXPECT_TRUE(s.colour.empty());
}

TEST(SceneCloud, ColoursOfAnOrganizedCloudBecomeTheSceneImage) {
  TempDir dir;
  pcl::PointCloud<pcl::PointXYZRGB> c(2, 2);
  for (auto& p : c.points) {
    p.x = 0.1f;
    p.y = 0.1f;
    p.z = 0.5f;
    p.r = 200;
    p.g = 10;
    p.b = 20;
  }
  pcl::io::savePLYFileBinary((dir / "c.ply").string(), c);
  const SceneScan s = readSceneCloud(dir / "c.ply");
  ASSERT_EQ(s.colour.rows, 2);
  EXPECT_EQ(s.colour(1, 1), cv::Vec3b(20, 10, 200));  // BGR
}

TEST(SceneCloud, OnePointPerPixelBinaryPlyReadsTheSameAsThroughPcl) {
  // The synthetic scenes' layout (the fast reader): obj_info columns and rows,
  // float x y z and uchar red green blue per pixel, NaN where no return. The
  // same points written as ASCII go through PCL.
  TempDir dir;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float xyz[6][3] = {{0.f, 0.f, 0.4f}, {0.01f, 0.f, 0.41f}, {nan, nan, nan},
                           {0.f, 0.02f, 0.5f}, {0.f, 0.f, 0.f}, {0.03f, 0.02f, 0.6f}};
  const unsigned char rgb[6][3] = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}, {13, 14, 15}, {250, 128, 0}};
  const std::string header_body =
      "comment test\nobj_info num_cols 3\nobj_info num_rows 2\nelement vertex 6\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  {
    std::ofstream b(dir / "b.ply", std::ios::binary);
    b << "ply\nformat binary_little_endian 1.0\n" << header_body;
    for (int i = 0; i < 6; ++i) {
      b.write(reinterpret_cast<const char*>(xyz[i]), 12);
      b.write(reinterpret_cast<const char*>(rgb[i]), 3);
    }
    std::ofstream a(dir / "a.ply");
    a << "ply\nformat ascii 1.0\n" << header_body;
    for (int i = 0; i < 6; ++i) {
      a << xyz[i][0] << ' ' << xyz[i][1] << ' ' << xyz[i][2] << ' ' << int(rgb[i][0]) << ' ' << int(rgb[i][1]) << ' '
        << int(rgb[i][2]) << '\n';
    }
  }
  const SceneScan fast = readSceneCloud(dir / "b.ply");
  const SceneScan pcl_read = readSceneCloud(dir / "a.ply");
  for (const SceneScan* s : {&fast, &pcl_read}) {
    ASSERT_EQ(s->cloud.width, 3u);
    ASSERT_EQ(s->cloud.height, 2u);
    EXPECT_TRUE(std::isnan(s->cloud(2, 0).z));
    EXPECT_TRUE(std::isnan(s->cloud(1, 1).z));  // (0, 0, 0) = no return
    EXPECT_FLOAT_EQ(s->cloud(2, 1).z, 0.6f);
    EXPECT_FALSE(s->cloud.is_dense);
  }
  ASSERT_EQ(fast.colour.rows, 2);
  EXPECT_EQ(fast.colour(1, 2), cv::Vec3b(0, 128, 250));  // BGR
  std::filesystem::resize_file(dir / "b.ply", std::filesystem::file_size(dir / "b.ply") - 5);
  EXPECT_THROW(readSceneCloud(dir / "b.ply"), InputError);
}

namespace {
/// A 4 x 3 camera with the principal point off-centre, so that u and v matter.
Camera smallCamera() {
  Camera cam;
  cam.fx = 100;
  cam.fy = 120;
  cam.cx = 1.5;
  cam.cy = 0.5;
  cam.width = 4;
  cam.height = 3;
  return cam;
}

template <class Fn>
void expectInputError(Fn&& fn, const std::string& input, const std::string& words) {
  try {
    fn();
    FAIL() << "no error for " << input;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(input), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(DepthImage, PixelsBackProjectThroughTheIntrinsicsAndZeroIsNoReturn) {
  TempDir dir;
  cv::Mat1w depth(3, 4, std::uint16_t(5000));  // 0.5 m at 0.1 mm per count
  depth(2, 3) = 12345;
  depth(1, 0) = 0;
  cv::imwrite((dir / "depth.png").string(), depth);
  cv::Mat3b rgb(3, 4, cv::Vec3b(1, 2, 3));
  rgb(2, 3) = cv::Vec3b(9, 8, 7);
  cv::imwrite((dir / "rgb.png").string(), rgb);

  const SceneScan s = readScene({dir / "depth.png", dir / "rgb.png", 1e-4}, smallCamera());
  ASSERT_EQ(s.cloud.width, 4u);
  ASSERT_EQ(s.cloud.height, 3u);
  const pcl::PointXYZ& p = s.cloud(3, 2);  // (u, v)
  EXPECT_NEAR(p.z, 1.2345, 1e-6);
  EXPECT_NEAR(p.x, 1.2345 * (3 - 1.5) / 100, 1e-6);
  EXPECT_NEAR(p.y, 1.2345 * (2 - 0.5) / 120, 1e-6);
  EXPECT_TRUE(std::isnan(s.cloud(0, 1).z));
  EXPECT_FALSE(s.cloud.is_dense);
  EXPECT_EQ(countValid(s.cloud), 11u);
  ASSERT_EQ(s.colour.rows, 3);
  EXPECT_EQ(s.colour(2, 3), cv::Vec3b(9, 8, 7));

  // The unit scales z, and a .ply still goes to the PLY reader.
  EXPECT_NEAR(readScene({dir / "depth.png", std::nullopt, 1e-3}, smallCamera()).cloud(3, 2).z, 12.345, 1e-5);
  pcl::io::savePLYFileBinary((dir / "c.ply").string(), smallOrganized());
  EXPECT_EQ(readScene({dir / "c.ply", std::nullopt, 1e-3}, smallCamera()).cloud.width, 4u);
}

TEST(DepthImage, BadDepthOrColourImagesNameTheFileAndTheProblem) {
  TempDir dir;
  const Camera cam = smallCamera();
  const auto depth = dir / "depth.png";
  expectInputError([&] { readScene({depth, std::nullopt, 1e-3}, cam); }, "depth.png", "file not found");
  cv::imwrite(depth.string(), cv::Mat1b(3, 4, std::uint8_t(50)));
  expectInputError([&] { readScene({depth, std::nullopt, 1e-3}, cam); }, "depth.png", "16-bit single-channel");
  cv::imwrite(depth.string(), cv::Mat1w(4, 5, std::uint16_t(500)));
  expectInputError([&] { readScene({depth, std::nullopt, 1e-3}, cam); }, "depth.png", "5 x 4 but the camera is 4 x 3");
  cv::imwrite(depth.string(), cv::Mat1w(3, 4, std::uint16_t(0)));
  expectInputError([&] { readScene({depth, std::nullopt, 1e-3}, cam); }, "depth.png", "no valid pixel");
  {
    std::ofstream f(depth, std::ios::binary);
    f << "\x89PNG not really";
  }
  expectInputError([&] { readScene({depth, std::nullopt, 1e-3}, cam); }, "depth.png", "not a readable PNG");
  cv::imwrite(depth.string(), cv::Mat1w(3, 4, std::uint16_t(500)));
  expectInputError([&] { readScene({depth, dir / "rgb.png", 1e-3}, cam); }, "rgb.png", "file not found");
  cv::imwrite((dir / "rgb.png").string(), cv::Mat3b(2, 4, cv::Vec3b(0, 0, 0)));
  expectInputError([&] { readScene({depth, dir / "rgb.png", 1e-3}, cam); }, "rgb.png", "4 x 2 but the depth image is 4 x 3");
  expectInputError([&] { readScene({depth, std::nullopt, -1.0}, cam); }, "depth.png", "depth unit");
}

TEST(Png, ReadsWhatOpenCvWroteExactlyAndOpenCvReadsWhatItWrites) {
  TempDir dir;
  cv::Mat1w deep(7, 9);
  cv::randu(deep, 0, 65536);
  deep(0, 0) = 0, deep(6, 8) = 65535;
  cv::imwrite((dir / "d.png").string(), deep);
  const cv::Mat d = readPng(dir / "d.png");
  ASSERT_EQ(d.type(), CV_16UC1);
  EXPECT_EQ(cv::countNonZero(d != deep), 0);  // depth counts as stored: no gamma, no byte swap

  cv::Mat3b bgr(5, 6);
  cv::randu(bgr, 0, 256);
  cv::imwrite((dir / "c.png").string(), bgr);
  const cv::Mat c = readPng(dir / "c.png");
  ASSERT_EQ(c.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(c, bgr, cv::NORM_INF), 0.0);  // BGR order kept
  EXPECT_EQ(cv::norm(readPngColour(dir / "c.png"), bgr, cv::NORM_INF), 0.0);
  cv::imwrite((dir / "g.png").string(), cv::Mat1b(2, 3, std::uint8_t(77)));
  EXPECT_EQ(readPngColour(dir / "g.png")(1, 2), cv::Vec3b(77, 77, 77));

  writePngAtomic(dir / "w.png", bgr);
  EXPECT_EQ(cv::norm(cv::imread((dir / "w.png").string(), cv::IMREAD_UNCHANGED), bgr, cv::NORM_INF), 0.0);
}

TEST(Png, TruncatedOrForeignFilesNameTheFile) {
  TempDir dir;
  cv::Mat1w deep(40, 50);
  cv::randu(deep, 0, 65536);  // incompressible, so that the cut falls inside the pixel data
  std::vector<uchar> bytes;
  cv::imencode(".png", deep, bytes);
  std::ofstream(dir / "cut.png", std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                         static_cast<std::streamsize>(bytes.size() / 2));
  expectInputError([&] { readPng(dir / "cut.png"); }, "cut.png", "corrupt PNG");
  cv::imwrite((dir / "j.jpg").string(), cv::Mat3b(4, 4, cv::Vec3b(1, 2, 3)));
  expectInputError([&] { readPng(dir / "j.jpg"); }, "j.jpg", "not a readable PNG");
  expectInputError([&] { readPng(dir / "none.png"); }, "none.png", "file not found");
  EXPECT_THROW(writePngAtomic(dir / "missing" / "w.png", cv::Mat3b(2, 2)), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
}

TEST(SceneCloud, APlyWithoutXyzIsAnError) {
  TempDir dir;
  std::ofstream(dir / "n.ply") << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float intensity\nend_header\n0.5\n";
  try {
    readSceneCloud(dir / "n.ply");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x, y, z"), std::string::npos) << e.what();
  }
}

TEST(Mask, AnyNonZeroChannelIsInsideAndAlphaIsIgnored) {
  TempDir dir;
  cv::Mat4b rgba(5, 5, cv::Vec4b(0, 0, 0, 255));
  rgba(2, 3) = cv::Vec4b(0, 9, 0, 255);
  cv::imwrite((dir / "m.png").string(), rgba);
  const cv::Mat1b m = readMask(dir / "m.png");
  EXPECT_EQ(cv::countNonZero(m), 1);
  EXPECT_EQ(m(2, 3), 255);
  cv::Mat_<std::uint16_t> deep(4, 4, std::uint16_t(0));
  deep(0, 0) = 1000;
  cv::imwrite((dir / "d.png").string(), deep);
  EXPECT_EQ(cv::countNonZero(readMask(dir / "d.png")), 1);
  std::ofstream(dir / "bad.png") << "not a png";
  EXPECT_THROW(readMask(dir / "bad.png"), InputError);
}

TEST(Task, RelativePathsResolveAgainstTheTaskFolderAndCameraIsOptional) {
  TempDir dir;
  std::filesystem::create_directories(dir / "sub");
  writeJsonFileAtomic(dir / "sub" / "task.json",
                      Json{{"type", "unidiffgrasp.task"}, {"version", 1}, {"id", "x"}, {"instruction", "pour water"},
                           {"object", "kettle"}, {"parts", {"handle"}}, {"mode", "single"}, {"scene", "scene.ply"},
                           {"object_mask", nullptr}, {"part_masks", {"/abs/part.png"}}});
  const Task t = loadTask(dir / "sub" / "task.json");
  EXPECT_EQ(t.scene, std::filesystem::absolute(dir / "sub") / "scene.ply");
  EXPECT_EQ(t.part_masks.at(0), std::filesystem::path("/abs/part.png"));
  EXPECT_FALSE(t.object_mask.has_value());
  EXPECT_FALSE(t.camera.has_value());
  EXPECT_EQ(t.mode, ArmMode::Single);
}

TEST(Result, IsWrittenWholeWithTheContractFields) {
  TempDir dir;
  Result r;
  r.id = "abc";
  r.mode = ArmMode::Dual;
  r.status = ResultStatus::Ok;
  GraspResult g;
  g.arm = "left";
  g.T_base_grasp.translation() = Eigen::Vector3d(0.7, 0.1, -0.1);
  g.width = 0.02;
  g.open_width = 0.0577;
  g.joint_positions = {{"left_s0", 0.1}};
  r.grasps.push_back(g);
  r.candidates = {{"sampled", 256}};
  r.timing_ms = {{"diffusion", 12.5}};
  writeResult(dir / "result.json", r);
  const Json j = readJsonFile(dir / "result.json");
  EXPECT_EQ(j["type"], "unidiffgrasp.result");
  EXPECT_EQ(j["mode"], "dual");
  EXPECT_EQ(j["status"], "ok");
  EXPECT_DOUBLE_EQ(j["grasps"][0]["T_base_grasp"][1][3].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j["grasps"][0]["joint_positions"]["left_s0"].get<double>(), 0.1);
  EXPECT_FALSE(j.contains("reason"));
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);  // no temporary left
}

TEST(Transform, RigidityChecksAndReorthonormalisation) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  EXPECT_TRUE(isRigid(m));
  m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  EXPECT_TRUE(isRigid(m));
  Eigen::Matrix4d mirror = Eigen::Matrix4d::Identity();
  mirror(2, 2) = -1;  // det -1
  EXPECT_FALSE(isRigid(mirror));
  Eigen::Matrix4d nan = Eigen::Matrix4d::Identity();
  nan(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(isRigid(nan));
  EXPECT_THROW(toIsometry(mirror, "T"), InputError);
  Eigen::Matrix4d rounded = m;
  rounded(0, 0) += 3e-6;  // file round-off is accepted and cleaned up
  const Isometry3 t = toIsometry(rounded, "T");
  EXPECT_LT((t.linear().transpose() * t.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(rotationAngle(Eigen::Matrix3d::Identity(), m.topLeftCorner<3, 3>()), M_PI, 1e-9);
  EXPECT_NEAR(rotationAngle(Eigen::Matrix3d::Identity(), Eigen::AngleAxisd(1e-5, Eigen::Vector3d::UnitZ()).toRotationMatrix()),
              1e-5, 1e-12);
}
