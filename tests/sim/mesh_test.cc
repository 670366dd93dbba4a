#include "sim/mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace mrsim::sim {
namespace {

namespace fs = std::filesystem;

const std::string kMeshes = std::string(MRSIM_SOURCE_DIR) + "/tests/testdata/meshes/";
const std::string kAssets = std::string(MRSIM_SOURCE_DIR) + "/tests/testdata/malformed/assets/";
const Diagnostic kWhere{"worlds/test.world", 42, "<mesh><uri>", ""};

// Signed volume enclosed by the triangles (divergence theorem).
double Volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  return v;
}

double Area(const TriangleMesh& m) {
  double a = 0;
  for (const auto& t : m.triangles)
    a += 0.5 * (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
  return a;
}

using Point = std::tuple<double, double, double>;
Point Key(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

std::set<Point> DistinctPositions(const TriangleMesh& m) {
  std::set<Point> s;
  for (const auto& v : m.vertices) s.insert(Key(v));
  return s;
}

// A triangle as the sorted triple of its corner positions (winding ignored).
using Tri = std::array<Point, 3>;
Tri SortedTri(Point a, Point b, Point c) {
  Tri t{a, b, c};
  std::sort(t.begin(), t.end());
  return t;
}

// The facets of an ASCII STL file, read without assimp.
std::multiset<Tri> StlFacets(const std::string& path) {
  std::ifstream in(path);
  std::multiset<Tri> out;
  std::vector<Point> corners;
  std::string word;
  while (in >> word) {
    if (word != "vertex") continue;
    double x, y, z;
    in >> x >> y >> z;
    corners.emplace_back(x, y, z);
    if (corners.size() == 3) {
      out.insert(SortedTri(corners[0], corners[1], corners[2]));
      corners.clear();
    }
  }
  return out;
}

std::multiset<Tri> MeshTriangles(const TriangleMesh& m) {
  std::multiset<Tri> out;
  for (const auto& t : m.triangles) out.insert(SortedTri(Key(m.vertices[t[0]]), Key(m.vertices[t[1]]), Key(m.vertices[t[2]])));
  return out;
}

class TempDir {
 public:
  TempDir() {
    path_ = fs::path(::testing::TempDir()) /
            ("mesh_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string Path(const std::string& name) const { return (path_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

 private:
  fs::path path_;
};

// The diagnostic LoadMesh throws; fails the test if the mesh was accepted.
Diagnostic Rejection(const std::string& path, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones(),
                     const MeshLimits& limits = {}) {
  try {
    LoadMesh(path, scale, kWhere, limits);
  } catch (const FileError& e) {
    EXPECT_EQ(e.diagnostics().size(), 1u);
    return e.diagnostics().at(0);
  }
  ADD_FAILURE() << path << " accepted";
  return {};
}

TEST(LoadMesh, StlCubeHasTheFileFacetsAndBounds) {
  const std::string path = kMeshes + "cube.stl";
  const TriangleMesh m = LoadMesh(path, Eigen::Vector3d::Ones(), kWhere);
  const auto facets = StlFacets(path);
  ASSERT_EQ(facets.size(), 12u);
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(MeshTriangles(m), facets);
  EXPECT_EQ(DistinctPositions(m).size(), 8u);  // the cube's corners
  EXPECT_TRUE(m.bounds.min().isApprox(Eigen::Vector3d(-0.5, -0.5, 0)));
  EXPECT_TRUE(m.bounds.max().isApprox(Eigen::Vector3d(0.5, 0.5, 1)));
  EXPECT_NEAR(std::abs(Volume(m)), 1.0, 1e-12);
  EXPECT_NEAR(Area(m), 6.0, 1e-12);
}

TEST(LoadMesh, GltfCubeMatchesItsAccessors) {
  // cube.gltf: POSITION accessor count 8, min (-0.5, -0.5, 0), max (0.5, 0.5, 1);
  // index accessor count 36 = 12 triangles.
  const TriangleMesh m = LoadMesh(kMeshes + "cube.gltf", Eigen::Vector3d::Ones(), kWhere);
  EXPECT_EQ(m.triangles.size(), 36u / 3);
  EXPECT_EQ(DistinctPositions(m).size(), 8u);
  EXPECT_TRUE(m.bounds.min().isApprox(Eigen::Vector3d(-0.5, -0.5, 0)));
  EXPECT_TRUE(m.bounds.max().isApprox(Eigen::Vector3d(0.5, 0.5, 1)));
  EXPECT_NEAR(std::abs(Volume(m)), 1.0, 1e-6);  // float32 positions
  EXPECT_NEAR(Area(m), 6.0, 1e-6);
}

TEST(LoadMesh, ObjQuadsAreTriangulated) {
  // wedge.obj: 6 vertices, 2 triangles + 3 quads = 8 triangles.
  const TriangleMesh m = LoadMesh(kMeshes + "wedge.obj", Eigen::Vector3d::Ones(), kWhere);
  EXPECT_EQ(m.triangles.size(), 8u);
  EXPECT_EQ(DistinctPositions(m).size(), 6u);
  EXPECT_TRUE(m.bounds.min().isApprox(Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(m.bounds.max().isApprox(Eigen::Vector3d(2, 1, 0.5)));
  EXPECT_NEAR(std::abs(Volume(m)), 0.5, 1e-12);
  EXPECT_NEAR(Area(m), 2.0 + 1.5 + std::sqrt(5.0) / 2, 1e-12);
}

TEST(LoadMesh, EveryTriangleIndexIsValidAndNonDegenerate) {
  for (const char* f : {"cube.stl", "cube.gltf", "wedge.obj"}) {
    const TriangleMesh m = LoadMesh(kMeshes + f, Eigen::Vector3d::Ones(), kWhere);
    for (const auto& t : m.triangles) {
      for (int i : t) {
        EXPECT_GE(i, 0) << f;
        EXPECT_LT(i, static_cast<int>(m.vertices.size())) << f;
      }
      EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) << f;
    }
  }
}

TEST(LoadMesh, ScaleAppliesPerAxis) {
  const Eigen::Vector3d s(2.0, 3.0, 0.5);
  const TriangleMesh m = LoadMesh(kMeshes + "cube.stl", s, kWhere);
  EXPECT_TRUE(m.bounds.min().isApprox(Eigen::Vector3d(-1.0, -1.5, 0)));
  EXPECT_TRUE(m.bounds.max().isApprox(Eigen::Vector3d(1.0, 1.5, 0.5)));
  EXPECT_NEAR(std::abs(Volume(m)), 2.0 * 3.0 * 0.5, 1e-12);
}

TEST(LoadMesh, RejectsNonPositiveOrNonFiniteScale) {
  for (const Eigen::Vector3d& s : {Eigen::Vector3d(1, 0, 1), Eigen::Vector3d(-1, 1, 1),
                                   Eigen::Vector3d(1, 1, std::nan("")), Eigen::Vector3d(INFINITY, 1, 1)})
    Rejection(kMeshes + "cube.stl", s);
}

TEST(LoadMesh, RejectsVerticesBeyondTheRangeLimit) {
  // Corners at +-0.5 scaled by 1e7 land at 5e6 m, beyond 1e6 m.
  Rejection(kMeshes + "cube.stl", Eigen::Vector3d::Constant(1e7));
}

TEST(LoadMesh, ReportsProblemsAtTheReferencingElement) {
  const Diagnostic d = Rejection(kAssets + "corrupt.obj");
  EXPECT_EQ(d.file, kWhere.file);
  EXPECT_EQ(d.line, kWhere.line);
  EXPECT_EQ(d.element, kWhere.element);
  EXPECT_NE(d.message.find("corrupt.obj"), std::string::npos) << d.message;
}

TEST(LoadMesh, RejectsCorruptObjAndStl) {
  Rejection(kAssets + "corrupt.obj");
  Rejection(kAssets + "corrupt.stl");
}

TEST(LoadMesh, RejectsNonFiniteVertices) {
  Rejection(kAssets + "nan_vertex.obj");
  TempDir dir;
  Rejection(dir.Write("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n"));
  Rejection(dir.Write("huge.obj", "v 0 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n"));
}

TEST(LoadMesh, RejectsUnsupportedExtensionsEvenIfTheFileExists) {
  EXPECT_NE(Rejection(kAssets + "model.dae").message.find("unsupported"), std::string::npos);
  TempDir dir;
  // Valid OBJ text under another name is still refused: the extension decides.
  Rejection(dir.Write("tri.ply", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  Rejection(dir.Write("tri", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
}

TEST(LoadMesh, RejectsMissingEmptyAndDirectoryPaths) {
  EXPECT_NE(Rejection(kMeshes + "no_such_mesh.stl").message.find("not found"), std::string::npos);
  TempDir dir;
  Rejection(dir.Write("empty.obj", ""));
  fs::create_directories(dir.Path("dir.obj"));
  Rejection(dir.Path("dir.obj"));
}

TEST(LoadMesh, RejectsMeshesWithoutTriangles) {
  TempDir dir;
  Rejection(dir.Write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"));
  Rejection(dir.Write("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n"));
}

TEST(LoadMesh, RejectsOutOfRangeFaceIndices) {
  TempDir dir;
  Rejection(dir.Write("badindex.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n"));
}

TEST(LoadMesh, EnforcesTheFileSizeAndElementLimits) {
  const std::string path = kMeshes + "cube.stl";
  MeshLimits small_file;
  small_file.max_file_bytes = static_cast<long long>(fs::file_size(path)) - 1;
  Rejection(path, Eigen::Vector3d::Ones(), small_file);
  MeshLimits few_triangles;
  few_triangles.max_triangles = 11;  // the cube has 12
  Rejection(path, Eigen::Vector3d::Ones(), few_triangles);
  MeshLimits few_vertices;
  few_vertices.max_vertices = 7;  // the cube has at least 8
  Rejection(path, Eigen::Vector3d::Ones(), few_vertices);
  MeshLimits exact;
  exact.max_file_bytes = static_cast<long long>(fs::file_size(path));
  exact.max_triangles = 12;
  EXPECT_NO_THROW(LoadMesh(path, Eigen::Vector3d::Ones(), kWhere, exact));
}

// glTF files are checked against the glTF 2.0 rules before assimp reads
// them: each case breaks one rule of the valid cube.gltf and must be refused
// naming the element that breaks it.
std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

void ExpectGltfRejected(const TempDir& dir, const std::string& name, const std::string& text,
                        const std::vector<std::string>& words) {
  const Diagnostic d = Rejection(dir.Write(name, text));
  for (const auto& w : words) EXPECT_NE(d.message.find(w), std::string::npos) << d.message << " lacks " << w;
}

TEST(LoadMesh, GltfBrokenStructureIsRefusedNamingTheElement) {
  TempDir dir;
  const std::string cube = ReadBytes(kMeshes + "cube.gltf");
  ASSERT_NO_THROW(LoadMesh(dir.Write("ok.gltf", cube), Eigen::Vector3d::Ones(), kWhere));
  ExpectGltfRejected(dir, "ct.gltf", Replaced(cube, "\"componentType\": 5126", "\"comqonentType\": 5126"),
                     {"accessors[0]", "componentType"});
  ExpectGltfRejected(dir, "ct2.gltf", Replaced(cube, "\"componentType\": 5123", "\"componentType\": 5124"),
                     {"accessors[1]", "componentType"});
  // 9 VEC3 floats need 108 bytes; the view has 96.
  ExpectGltfRejected(dir, "count.gltf", Replaced(cube, "\"count\": 8", "\"count\": 9"), {"accessors[0]", "96"});
  ExpectGltfRejected(dir, "type.gltf", Replaced(cube, "\"type\": \"VEC3\"", "\"type\": \"VEC7\""),
                     {"accessors[0]", "type"});
  // The second view, 96 + 100 bytes, runs past the 168-byte buffer.
  ExpectGltfRejected(dir, "view.gltf", Replaced(cube, "\"byteOffset\": 96, \"byteLength\": 72", "\"byteOffset\": 96, \"byteLength\": 100"),
                     {"bufferViews[1]", "168"});
  ExpectGltfRejected(dir, "viewbuf.gltf", Replaced(cube, "{\"buffer\": 0, \"byteOffset\": 96", "{\"buffer\": 1, \"byteOffset\": 96"),
                     {"bufferViews[1]", "buffer"});
  // The data URI holds 168 bytes.
  ExpectGltfRejected(dir, "buf.gltf", Replaced(cube, "\"byteLength\": 168", "\"byteLength\": 1000"),
                     {"buffers[0]", "data URI"});
  ExpectGltfRejected(dir, "buflen.gltf", Replaced(cube, "\"byteLength\": 168, ", ""), {"buffers[0]", "byteLength"});
  ExpectGltfRejected(dir, "idx.gltf", Replaced(cube, "\"indices\": 1", "\"indices\": 2"), {"meshes[0]", "indices"});
  ExpectGltfRejected(dir, "attr.gltf", Replaced(cube, "\"POSITION\": 0", "\"POSITION\": -1"),
                     {"meshes[0]", "POSITION"});
  ExpectGltfRejected(dir, "cycle.gltf",
                     Replaced(cube, "\"nodes\": [{\"mesh\": 0}]", "\"nodes\": [{\"mesh\": 0, \"children\": [1]}, {\"children\": [0]}]"),
                     {"nodes[", "cycle"});
  ExpectGltfRejected(dir, "scene.gltf", Replaced(cube, "\"scene\": 0", "\"scene\": 3"), {"scene"});
  const std::string deep = std::string(100, '[') + std::string(100, ']');
  ExpectGltfRejected(dir, "deep.gltf", Replaced(cube, "\"asset\": {", "\"extras\": " + deep + ", \"asset\": {"),
                     {"nested deeper"});
  ExpectGltfRejected(dir, "json.gltf", cube.substr(0, cube.size() / 2), {"JSON"});
}

TEST(LoadMesh, GlbChunksAndBufferAreChecked) {
  TempDir dir;
  // The seed corpus's GLB cube: its first byte picks the format in the fuzz target.
  const std::string glb = ReadBytes(std::string(MRSIM_SOURCE_DIR) + "/tests/fuzz/corpus/mesh/glb_cube").substr(1);
  ASSERT_NO_THROW(LoadMesh(dir.Write("ok.glb", glb), Eigen::Vector3d::Ones(), kWhere));
  // The buffer claims more bytes than the BIN chunk holds (same JSON length).
  ExpectGltfRejected(dir, "bin.glb", Replaced(glb, "\"byteLength\": 168", "\"byteLength\": 999"),
                     {"buffers[0]", "BIN chunk"});
  ExpectGltfRejected(dir, "short.glb", glb.substr(0, glb.size() - 40), {"GLB"});
  std::string version = glb;
  version[4] = 3;
  ExpectGltfRejected(dir, "version.glb", version, {"GLB header", "version"});
  // The fuzzer's input that made assimp allocate beyond 2 GB: an accessor's
  // componentType misspelt and the buffer's byteLength damaged.
  const std::string oom =
      ReadBytes(std::string(MRSIM_SOURCE_DIR) + "/tests/fuzz/regressions/mesh/glb_accessor_without_component_type");
  ExpectGltfRejected(dir, "oom.glb", oom.substr(1), {"invalid glTF"});
}

TEST(IsSupportedMeshFile, AcceptsObjStlGltfGlbInAnyCase) {
  for (const char* p : {"a.obj", "b.stl", "c.gltf", "d.glb", "E.OBJ", "dir/f.Stl", "g.GlTf", "/abs/h.GLB"})
    EXPECT_TRUE(IsSupportedMeshFile(p)) << p;
  for (const char* p : {"a.dae", "b.ply", "c.fbx", "d.3ds", "obj", "e.obj.txt", "f", "g.", "stl/h"})
    EXPECT_FALSE(IsSupportedMeshFile(p)) << p;
}

TEST(ToObj, WritesOneBasedFacesAndFullPrecisionVertices) {
  TriangleMesh m;
  m.vertices = {{0.1, -2.0 / 3.0, 1e-7}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  const std::string obj = ToObj(m);
  std::istringstream in(obj);
  std::string tag;
  double x, y, z;
  in >> tag >> x >> y >> z;
  EXPECT_EQ(tag, "v");
  EXPECT_EQ(x, 0.1);
  EXPECT_EQ(y, -2.0 / 3.0);
  EXPECT_EQ(z, 1e-7);
  EXPECT_NE(obj.find("\nf 1 2 3\n"), std::string::npos) << obj;
}

TEST(ToObj, RoundTripsThroughLoadMesh) {
  const TriangleMesh a = LoadMesh(kMeshes + "wedge.obj", Eigen::Vector3d(2.0, 0.25, 8.0), kWhere);
  TempDir dir;
  const TriangleMesh b = LoadMesh(dir.Write("round.obj", ToObj(a)), Eigen::Vector3d::Ones(), kWhere);
  EXPECT_EQ(MeshTriangles(a), MeshTriangles(b));
  EXPECT_EQ(DistinctPositions(a), DistinctPositions(b));
}

}  // namespace
}  // namespace mrsim::sim
