#include "sim/urdf_model.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <fstream>
#include <sstream>
#include <string>

namespace mrsim::sim {
namespace {

const std::string kSrc = MRSIM_SOURCE_DIR;
const std::string kEpuck = kSrc + "/models/epuck.urdf";
const std::string kAssets = kSrc + "/tests/testdata/malformed/assets/";

// 1-based number of the first line of `text` containing `needle`, 0 if none.
int LineOf(const std::string& text, const std::string& needle) {
  const size_t pos = text.find(needle);
  if (pos == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The diagnostics of a rejected input; fails the test if it was accepted.
std::vector<Diagnostic> Rejections(const std::string& xml, const std::string& file = "mem/robot.urdf") {
  try {
    ParseUrdf(xml, file);
  } catch (const FileError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "accepted:\n" << xml;
  return {};
}

bool HasLine(const std::vector<Diagnostic>& d, int line) {
  for (const auto& x : d)
    if (x.line == line) return true;
  return false;
}

// A minimal valid two-link robot; each malformed case changes one piece.
std::string Robot(const std::string& mass = "1.0", const std::string& inertia = "ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\"",
                  const std::string& axis = "0 1 0", const std::string& box = "0.2 0.1 0.05") {
  return "<?xml version=\"1.0\"?>\n"
         "<robot name=\"mini\">\n"
         "  <link name=\"base\">\n"
         "    <inertial>\n"
         "      <mass value=\"" + mass + "\"/>\n"
         "      <inertia " + inertia + " ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\n"
         "    </inertial>\n"
         "    <collision><geometry><box size=\"" + box + "\"/></geometry></collision>\n"
         "  </link>\n"
         "  <link name=\"wheel\">\n"
         "    <inertial><mass value=\"0.1\"/><inertia ixx=\"1e-4\" iyy=\"1e-4\" izz=\"1e-4\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>\n"
         "  </link>\n"
         "  <joint name=\"spin\" type=\"continuous\">\n"
         "    <parent link=\"base\"/><child link=\"wheel\"/>\n"
         "    <origin xyz=\"0 0.1 0\"/>\n"
         "    <axis xyz=\"" + axis + "\"/>\n"
         "  </joint>\n"
         "</robot>\n";
}

TEST(LoadUrdf, EpuckHasTheSpecifiedLinksSortedByName) {
  const UrdfModel m = LoadUrdf(kEpuck);
  EXPECT_EQ(m.name, "epuck");
  EXPECT_EQ(m.file, kEpuck);
  EXPECT_EQ(m.root_link, "base_link");
  std::vector<std::string> names;
  for (const auto& l : m.links) names.push_back(l.name);
  EXPECT_EQ(names, (std::vector<std::string>{"back_caster", "base_link", "front_caster", "left_wheel", "right_wheel"}));
  ASSERT_EQ(m.joints.size(), 4u);
  for (size_t i = 1; i < m.joints.size(); ++i) EXPECT_LT(m.joints[i - 1].name, m.joints[i].name);
}

TEST(LoadUrdf, EpuckWeighsAbout150Grams) {
  const UrdfModel m = LoadUrdf(kEpuck);
  double total = 0;
  for (const auto& l : m.links) {
    ASSERT_TRUE(l.inertial) << l.name;
    EXPECT_GT(l.inertial->mass_kg, 0);
    total += l.inertial->mass_kg;
  }
  EXPECT_NEAR(total, 0.150, 0.005);
}

TEST(LoadUrdf, EpuckInertiasArePositiveDefinite) {
  const UrdfModel m = LoadUrdf(kEpuck);
  for (const auto& l : m.links) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(l.inertial->inertia_kgm2);
    EXPECT_GT(es.eigenvalues().minCoeff(), 0) << l.name;
  }
  // The body is a solid cylinder r = 35 mm, h = 45 mm of 128 g: izz = m r^2 / 2.
  const auto& base = m.links[m.FindLink("base_link")];
  EXPECT_NEAR(base.inertial->inertia_kgm2(2, 2), 0.128 * 0.035 * 0.035 / 2, 1e-7);
}

TEST(LoadUrdf, EpuckWheelJointsAreContinuousWithUnitNonZeroAxes) {
  const UrdfModel m = LoadUrdf(kEpuck);
  int continuous = 0;
  for (const auto& j : m.joints) {
    if (j.kind != UrdfJointKind::kContinuous) continue;
    ++continuous;
    EXPECT_EQ(j.parent, "base_link");
    EXPECT_NEAR(j.axis.norm(), 1.0, 1e-12) << j.name;
    EXPECT_NEAR(std::abs(j.axis.y()), 1.0, 1e-12) << j.name;  // wheels spin about the base y axis
    EXPECT_GT(j.effort_limit, 0);
    EXPECT_GT(j.velocity_limit, 0);
  }
  EXPECT_EQ(continuous, 2);
  const int left = m.ParentJoint("left_wheel");
  ASSERT_GE(left, 0);
  EXPECT_EQ(m.joints[left].name, "left_wheel_joint");
  EXPECT_TRUE(m.joints[left].X_PJ.translation().isApprox(Eigen::Vector3d(0, 0.0265, 0.0205), 1e-12));
}

TEST(LoadUrdf, EpuckWheelsAre41MillimetreCylinders) {
  const UrdfModel m = LoadUrdf(kEpuck);
  for (const char* name : {"left_wheel", "right_wheel"}) {
    const auto& l = m.links[m.FindLink(name)];
    ASSERT_EQ(l.collisions.size(), 1u);
    EXPECT_EQ(l.collisions[0].kind, ShapeKind::kCylinder);
    EXPECT_DOUBLE_EQ(2 * l.collisions[0].radius_m, 0.041);
    // Cylinder axis (shape z) along the link y axis: rpy = (-pi/2, 0, 0).
    const Eigen::Vector3d z = l.collisions[0].X_LS.linear().col(2);
    EXPECT_NEAR(std::abs(z.y()), 1.0, 1e-12) << name;
  }
}

TEST(UrdfModel, FindLinkAndParentJointReportMissingAsMinusOne) {
  const UrdfModel m = LoadUrdf(kEpuck);
  EXPECT_EQ(m.FindLink("no_such_link"), -1);
  EXPECT_EQ(m.ParentJoint("base_link"), -1);  // the root has no parent joint
  EXPECT_EQ(m.links[m.FindLink("front_caster")].name, "front_caster");
}

TEST(ExtractDiffDrive, EpuckHasTheSpecifiedWheelsAndAxle) {
  const UrdfModel m = LoadUrdf(kEpuck);
  const DiffDriveModel dd = ExtractDiffDrive(m);
  EXPECT_DOUBLE_EQ(dd.wheel_radius_m, 0.0205);
  EXPECT_NEAR(dd.axle_length_m, 0.053, 1e-12);
  EXPECT_NEAR(dd.total_mass_kg, 0.150, 1e-12);
  EXPECT_EQ(m.joints[dd.left_joint].name, "left_wheel_joint");
  EXPECT_EQ(m.joints[dd.right_joint].name, "right_wheel_joint");
  EXPECT_EQ(dd.left_axis_sign, 1.0);
  EXPECT_EQ(dd.right_axis_sign, 1.0);
  EXPECT_DOUBLE_EQ(dd.wheel_max_torque_nm, 0.02);
  EXPECT_DOUBLE_EQ(dd.wheel_max_speed_radps, 6.5);
  // Body Ø 70 mm; top of the 45 mm body centred 27.5 mm up is 50 mm.
  EXPECT_NEAR(dd.body_radius_m, 0.035, 1e-12);
  EXPECT_NEAR(dd.body_height_m, 0.050, 1e-12);
}

TEST(ExtractDiffDrive, RejectsARobotWithOneWheelJoint) {
  const UrdfModel m = LoadUrdf(kAssets + "one_wheel.urdf");
  EXPECT_THROW(ExtractDiffDrive(m), FileError);
}

TEST(ParseUrdf, AcceptsTheMinimalRobot) {
  const UrdfModel m = ParseUrdf(Robot(), "mem/robot.urdf");
  EXPECT_EQ(m.name, "mini");
  EXPECT_EQ(m.root_link, "base");
  ASSERT_EQ(m.links.size(), 2u);
  EXPECT_EQ(m.links[0].line, LineOf(Robot(), "<link name=\"base\">"));
  ASSERT_EQ(m.links[0].collisions.size(), 1u);
  EXPECT_TRUE(m.links[0].collisions[0].box_size_m.isApprox(Eigen::Vector3d(0.2, 0.1, 0.05)));
  EXPECT_DOUBLE_EQ(m.links[0].inertial->mass_kg, 1.0);
  ASSERT_EQ(m.joints.size(), 1u);
  EXPECT_EQ(m.joints[0].line, LineOf(Robot(), "<joint name=\"spin\""));
}

TEST(ParseUrdf, NormalisesTheJointAxis) {
  const UrdfModel m = ParseUrdf(Robot("1.0", "ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\"", "0 3 4"), "mem/robot.urdf");
  EXPECT_TRUE(m.joints[0].axis.isApprox(Eigen::Vector3d(0, 0.6, 0.8), 1e-12));
}

TEST(ParseUrdf, RejectsNanMassWithItsLine) {
  const std::string xml = Robot("nan");
  const auto d = Rejections(xml);
  ASSERT_FALSE(d.empty());
  EXPECT_TRUE(HasLine(d, LineOf(xml, "<mass value=\"nan\"")));
  EXPECT_EQ(d[0].file, "mem/robot.urdf");
}

TEST(ParseUrdf, RejectsZeroAndNegativeMass) {
  for (const char* mass : {"0", "-1.0"}) {
    const std::string xml = Robot(mass);
    EXPECT_TRUE(HasLine(Rejections(xml), LineOf(xml, "<mass value="))) << mass;
  }
}

TEST(ParseUrdf, RejectsUnitSuffixedAndHexNumbers) {
  for (const char* mass : {"2.5kg", "0x10", "1e999", "inf"}) {
    const std::string xml = Robot(mass);
    EXPECT_TRUE(HasLine(Rejections(xml), LineOf(xml, "<mass value="))) << mass;
  }
  const std::string xml = Robot("1.0", "ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\"", "0 1 0", "0.2m 0.1 0.05");
  EXPECT_TRUE(HasLine(Rejections(xml), LineOf(xml, "<box size=")));
}

TEST(ParseUrdf, RejectsInertiaThatIsNotPositiveDefinite) {
  for (const char* inertia : {"ixx=\"0.1\" iyy=\"0.1\" izz=\"-0.1\"", "ixx=\"0\" iyy=\"0.1\" izz=\"0.1\""}) {
    const std::string xml = Robot("1.0", inertia);
    EXPECT_TRUE(HasLine(Rejections(xml), LineOf(xml, "<inertia "))) << inertia;
  }
}

TEST(ParseUrdf, RejectsPrincipalMomentsViolatingTheTriangleInequality) {
  // 0.1 + 0.1 < 0.5: no physical body has these moments.
  const std::string xml = Robot("1.0", "ixx=\"0.1\" iyy=\"0.1\" izz=\"0.5\"");
  EXPECT_TRUE(HasLine(Rejections(xml), LineOf(xml, "<inertia ")));
}

TEST(ParseUrdf, RejectsAZeroJointAxis) {
  const std::string xml = Robot("1.0", "ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\"", "0 0 0");
  EXPECT_TRUE(HasLine(Rejections(xml), LineOf(xml, "<axis xyz=\"0 0 0\"")));
}

TEST(ParseUrdf, RejectsTooFewAxisNumbers) {
  const std::string xml = Robot("1.0", "ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\"", "0 1");
  EXPECT_TRUE(HasLine(Rejections(xml), LineOf(xml, "<axis xyz=")));
}

TEST(ParseUrdf, RejectsNegativeBoxSize) {
  const std::string xml = Robot("1.0", "ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\"", "0 1 0", "0.2 -0.1 0.05");
  EXPECT_TRUE(HasLine(Rejections(xml), LineOf(xml, "<box size=")));
}

TEST(ParseUrdf, RejectsBrokenXmlAtTheLineOfTheError) {
  std::string xml = Robot();
  // Drop the closing tag of the first link: tinyxml2 reports a mismatch.
  const std::string close = "  </link>\n";
  xml.erase(xml.find(close), close.size());
  const auto d = Rejections(xml);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_GT(d[0].line, 0);
  EXPECT_NE(d[0].message.find("XML"), std::string::npos) << d[0].message;
}

TEST(ParseUrdf, RejectsAJointToAnUndefinedLink) {
  std::string xml = Robot();
  xml.replace(xml.find("<child link=\"wheel\"/>"), 21, "<child link=\"wheeel\"/>");
  EXPECT_TRUE(HasLine(Rejections(xml), LineOf(xml, "<joint name=\"spin\"")));
}

TEST(ParseUrdf, RejectsTwoRootsAndDuplicateLinks) {
  std::string two_roots = Robot();
  two_roots.replace(two_roots.find("</robot>"), 8,
                    "<link name=\"extra\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" "
                    "ixz=\"0\" iyz=\"0\"/></inertial></link>\n</robot>");
  EXPECT_FALSE(Rejections(two_roots).empty());
  std::string dup = Robot();
  dup.replace(dup.find("<link name=\"wheel\">"), 19, "<link name=\"base\">");
  EXPECT_TRUE(HasLine(Rejections(dup), LineOf(dup, "<link name=\"base\">\n    <inertial><mass value=\"0.1\"")));
}

TEST(ParseUrdf, RejectsAMovingLinkWithoutInertial) {
  std::string xml = Robot();
  const size_t a = xml.find("    <inertial><mass value=\"0.1\"");
  xml.erase(a, xml.find('\n', a) + 1 - a);
  EXPECT_FALSE(Rejections(xml).empty());
}

TEST(ParseUrdf, RejectsARootThatIsNotRobot) {
  const auto d = Rejections("<?xml version=\"1.0\"?>\n<sdf version=\"1.9\"/>\n");
  ASSERT_FALSE(d.empty());
  EXPECT_EQ(d[0].line, 2);
}

TEST(ParseUrdf, ResolvesRelativeMeshPathsFromTheUrdfDirectory) {
  std::string xml = Robot();
  xml.replace(xml.find("<box size=\"0.2 0.1 0.05\"/>"), 26, "<mesh filename=\"cube.stl\" scale=\"0.1 0.2 0.3\"/>");
  const std::string dir = kSrc + "/tests/testdata/meshes";
  const UrdfModel m = ParseUrdf(xml, dir + "/virtual.urdf");
  const auto& s = m.links[m.FindLink("base")].collisions.at(0);
  EXPECT_EQ(s.kind, ShapeKind::kMesh);
  EXPECT_EQ(s.mesh_path, dir + "/cube.stl");
  EXPECT_TRUE(s.mesh_scale.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
}

TEST(ParseUrdf, RejectsAMissingMeshFileAtTheMeshLine) {
  std::string xml = Robot();
  xml.replace(xml.find("<box size=\"0.2 0.1 0.05\"/>"), 26, "<mesh filename=\"no_such.stl\"/>");
  EXPECT_TRUE(HasLine(Rejections(xml, kSrc + "/tests/testdata/meshes/virtual.urdf"), LineOf(xml, "<mesh filename=")));
}

TEST(ParseUrdf, RejectsRemoteMeshUris) {
  std::string xml = Robot();
  xml.replace(xml.find("<box size=\"0.2 0.1 0.05\"/>"), 26, "<mesh filename=\"package://x/cube.stl\"/>");
  EXPECT_TRUE(HasLine(Rejections(xml), LineOf(xml, "<mesh filename=")));
}

// The corpus files differ from models/epuck.urdf in one line each.
struct CorpusCase {
  const char* file;
  const char* marker;  // text on the offending line
};

TEST(LoadUrdf, RejectsEveryCorpusUrdfAtTheOffendingLine) {
  const CorpusCase cases[] = {{"nan_mass.urdf", "value=\"nan\""},
                              {"negative_mass.urdf", "value=\"-0.128\""},
                              {"negative_inertia.urdf", "izz=\"-7.84e-05\""},
                              {"unit_suffix.urdf", "radius=\"35mm\""},
                              {"zero_axis.urdf", "<axis xyz=\"0 0 0\"/>"},
                              {"missing_mesh.urdf", "missing_body.stl"}};
  for (const auto& c : cases) {
    const std::string path = kAssets + c.file;
    const int line = LineOf(ReadFile(path), c.marker);
    ASSERT_GT(line, 0) << c.file;
    try {
      LoadUrdf(path);
      ADD_FAILURE() << c.file << " accepted";
    } catch (const FileError& e) {
      ASSERT_FALSE(e.diagnostics().empty());
      EXPECT_TRUE(HasLine(e.diagnostics(), line)) << c.file << ": " << e.what();
      EXPECT_EQ(e.diagnostics()[0].file, path);
    }
  }
}

TEST(LoadUrdf, RejectsDeepNestingWithoutCrashing) {
  EXPECT_THROW(LoadUrdf(kAssets + "deep.urdf"), FileError);
}

TEST(LoadUrdf, RejectsAMissingFile) {
  try {
    LoadUrdf(kAssets + "does_not_exist.urdf");
    ADD_FAILURE() << "accepted";
  } catch (const FileError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].file, kAssets + "does_not_exist.urdf");
  }
}

}  // namespace
}  // namespace mrsim::sim
