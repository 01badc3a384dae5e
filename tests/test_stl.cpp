// STL reader and writer: binary and ASCII formats, detection between them, transforms,
// degenerate triangles, and the errors for missing, corrupt and truncated files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scratch_dir.hpp"
#include "io/stl.hpp"

using namespace wheatdem;
namespace fs = std::filesystem;

namespace {

// A scratch folder per test, named for this file's tests.
class ScratchDir : public testing_support::ScratchDir {
 public:
  ScratchDir() : testing_support::ScratchDir("wheatdem_stl_") {}
};

using FloatTriangle = std::array<std::array<float, 3>, 3>;

void put_u32(std::string& s, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xFFu));
}
void put_f32(std::string& s, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  put_u32(s, u);
}

// A binary STL written byte by byte, as the format defines it (little-endian float32).
std::string binary_stl(const std::vector<FloatTriangle>& tris, const std::string& header = "wheatdem test") {
  std::string s = header;
  s.resize(80, ' ');
  put_u32(s, static_cast<std::uint32_t>(tris.size()));
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) put_f32(s, 0.0f);  // normal: readers must not trust it
    for (const auto& v : t)
      for (float c : v) put_f32(s, c);
    s.push_back('\0');
    s.push_back('\0');
  }
  return s;
}

void write_file(const fs::path& p, const std::string& bytes) {
  std::ofstream os(p, std::ios::binary);
  os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_file(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>()};
}

const std::vector<FloatTriangle> kSquare = {
    {{{0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {1.0f, 0.5f, 0.0f}}},
    {{{0.0f, 0.0f, 0.0f}, {1.0f, 0.5f, 0.0f}, {0.0f, 0.5f, 0.0f}}},
};

io::ScenarioError read_error(const fs::path& p) {
  try {
    io::read_stl(p);
  } catch (const io::ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "read_stl(" << p << ") did not throw";
  return io::ScenarioError("", 0, 0, "", "");
}

Vec3 vertex(const TriangleMesh& m, std::size_t tri, int corner) {
  return m.vertices[static_cast<std::size_t>(m.triangles[tri][static_cast<std::size_t>(corner)])];
}

}  // namespace

TEST(StlRead, BinaryMergesSharedVertices) {
  const ScratchDir dir;
  const fs::path p = dir / "square.stl";
  write_file(p, binary_stl(kSquare));
  int dropped = -1;
  const TriangleMesh m = io::read_stl(p, 1.0, {}, {}, &dropped);
  EXPECT_EQ(dropped, 0);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.vertices.size(), 4u);  // the diagonal's two vertices are shared
  EXPECT_EQ(vertex(m, 0, 2), (Vec3{1.0, 0.5, 0.0}));
  EXPECT_EQ(vertex(m, 1, 2), (Vec3{0.0, 0.5, 0.0}));
  EXPECT_EQ(m.name, "square");
}

TEST(StlRead, BinaryWhoseHeaderStartsWithSolid) {
  // Many exporters write "solid ..." into the binary header; the size decides.
  const ScratchDir dir;
  const fs::path p = dir / "solid_header.stl";
  write_file(p, binary_stl(kSquare, "solid exported by some CAD tool"));
  const TriangleMesh m = io::read_stl(p);
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(vertex(m, 0, 1), (Vec3{1.0, 0.0, 0.0}));
}

TEST(StlRead, BinaryToAsciiRoundTrip) {
  const ScratchDir d;
  write_file(d / "in.stl", binary_stl(kSquare));
  const TriangleMesh a = io::read_stl(d / "in.stl");
  io::write_stl_ascii(d / "out.stl", a);
  EXPECT_EQ(read_file(d / "out.stl").rfind("solid ", 0), 0u);
  const TriangleMesh b = io::read_stl(d / "out.stl");
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  ASSERT_EQ(a.triangles.size(), b.triangles.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) EXPECT_EQ(a.vertices[i], b.vertices[i]);
  for (std::size_t i = 0; i < a.triangles.size(); ++i) EXPECT_EQ(a.triangles[i], b.triangles[i]);
}

TEST(StlRead, AsciiRoundTripIsBitExact) {
  // Doubles with no short decimal form: the writer must print enough digits.
  TriangleMesh m;
  m.name = "odd numbers";
  m.vertices = {{0.1, 1.0 / 3.0, -2.0 / 7.0}, {1e-7, 0.7, 123456.789}, {-0.3, 0.2, 1e5 + 1.0 / 3.0}, {3.0, 2.0, 1.0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  const ScratchDir dir;
  const fs::path p = dir / "odd.stl";
  io::write_stl_ascii(p, m);
  const TriangleMesh r = io::read_stl(p);
  ASSERT_EQ(r.vertices.size(), m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); ++i) EXPECT_EQ(r.vertices[i], m.vertices[i]) << i;
  EXPECT_EQ(r.triangles, m.triangles);
}

TEST(StlRead, AsciiToleratesCaseAndSeveralSolids) {
  const ScratchDir dir;
  const fs::path p = dir / "two.stl";
  write_file(p,
             "SOLID first part\n FACET NORMAL 0 0 1\n OUTER LOOP\n VERTEX 0 0 0\n VERTEX 1 0 0\n VERTEX 0 1 +0\n"
             " ENDLOOP\n ENDFACET\nENDSOLID first part\n"
             "solid\nfacet normal 0 0 0 outer loop vertex 0 0 1 vertex 1 0 1 vertex 0 1 1 endloop endfacet\n"
             "endsolid\n");
  const TriangleMesh m = io::read_stl(p);
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.vertices.size(), 6u);
}

TEST(StlTransform, ScaleThenRotateXYZThenTranslate) {
  const ScratchDir dir;
  const fs::path p = dir / "one.stl";
  write_file(p, binary_stl({{{{0.0f, 1.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f}}}}));
  // Rotation about x first: (0,1,0) -> Rx(90) -> (0,0,1) -> Ry(90) -> (1,0,0). The other order
  // would give (0,0,1), so this pins the order.
  const TriangleMesh m = io::read_stl(p, 2.0, {90.0, 90.0, 0.0}, {10.0, 20.0, 30.0});
  const double tol = 1e-12;
  const Vec3 a = vertex(m, 0, 0), b = vertex(m, 0, 1), c = vertex(m, 0, 2);
  EXPECT_NEAR(a.x, 10.0 + 2.0, tol);
  EXPECT_NEAR(a.y, 20.0, tol);
  EXPECT_NEAR(a.z, 30.0, tol);
  // (1,0,0): Rx leaves it, Ry(90) -> (0,0,-1).
  EXPECT_NEAR(b.x, 10.0, tol);
  EXPECT_NEAR(b.y, 20.0, tol);
  EXPECT_NEAR(b.z, 30.0 - 2.0, tol);
  // (0,0,1): Rx(90) -> (0,-1,0), Ry leaves it.
  EXPECT_NEAR(c.x, 10.0, tol);
  EXPECT_NEAR(c.y, 20.0 - 2.0, tol);
  EXPECT_NEAR(c.z, 30.0, tol);

  // z last: (1,0,0) scaled by 3 -> Rz(90) -> (0,3,0).
  const TriangleMesh z = io::read_stl(p, 3.0, {0.0, 0.0, 90.0});
  EXPECT_NEAR(vertex(z, 0, 1).x, 0.0, tol);
  EXPECT_NEAR(vertex(z, 0, 1).y, 3.0, tol);
}

TEST(StlDegenerate, ZeroAreaTrianglesAreDroppedAndCounted) {
  const ScratchDir dir;
  const fs::path p = dir / "degenerate.stl";
  write_file(p, binary_stl({
                    {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},  // fine
                    {{{0, 0, 0}, {0, 0, 0}, {0, 1, 0}}},  // repeated vertex
                    {{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}},  // collinear
                    {{{5, 5, 5}, {5, 5, 5}, {5, 5, 5}}},  // a point
                }));
  int dropped = 0;
  const TriangleMesh m = io::read_stl(p, 1.0, {}, {}, &dropped);
  EXPECT_EQ(dropped, 3);
  EXPECT_EQ(m.triangles.size(), 1u);
  EXPECT_EQ(m.vertices.size(), 3u);  // vertices of dropped triangles are not kept
}

TEST(StlDegenerate, AllDegenerateIsAnError) {
  const ScratchDir dir;
  const fs::path p = dir / "flat.stl";
  write_file(p, binary_stl({{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}}}));
  const auto e = read_error(p);
  EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos) << e.what();
}

TEST(StlErrors, MissingFile) {
  const ScratchDir dir;
  const fs::path p = dir / "does_not_exist.stl";
  const auto e = read_error(p);
  EXPECT_EQ(e.file, p.string());
  EXPECT_EQ(e.line, 0);
  EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
}

TEST(StlErrors, EmptyFile) {
  const ScratchDir dir;
  const fs::path p = dir / "empty.stl";
  write_file(p, "");
  EXPECT_NE(std::string(read_error(p).what()).find("empty"), std::string::npos);
}

TEST(StlErrors, TruncatedBinary) {
  const ScratchDir dir;
  const fs::path p = dir / "cut.stl";
  std::string bytes = binary_stl({kSquare[0], kSquare[1], kSquare[0]});
  bytes.resize(bytes.size() - 20);
  write_file(p, bytes);
  const auto e = read_error(p);
  const std::string w = e.what();
  EXPECT_NE(w.find("counts 3 triangles"), std::string::npos) << w;
  EXPECT_NE(w.find("234 bytes"), std::string::npos) << w;  // 84 + 3 x 50
  EXPECT_NE(w.find("214 bytes"), std::string::npos) << w;
}

TEST(StlErrors, TruncatedBinaryWithSolidHeader) {
  const ScratchDir dir;
  const fs::path p = dir / "cut_solid.stl";
  std::string bytes = binary_stl(kSquare, "solid binary really");
  bytes.resize(bytes.size() - 7);
  write_file(p, bytes);
  const std::string w = read_error(p).what();
  // Neither reading works; the message must say why for both.
  EXPECT_NE(w.find("invalid ASCII STL"), std::string::npos) << w;
  EXPECT_NE(w.find("counts 2 triangles"), std::string::npos) << w;
}

TEST(StlErrors, TooShortForBinary) {
  const ScratchDir dir;
  const fs::path p = dir / "short.stl";
  write_file(p, std::string(40, '\x01'));
  const std::string w = read_error(p).what();
  EXPECT_NE(w.find("fewer than the 84"), std::string::npos) << w;
}

TEST(StlErrors, NonFiniteBinaryCoordinate) {
  const ScratchDir dir;
  const fs::path p = dir / "nan.stl";
  write_file(p, binary_stl({{{{0, 0, 0}, {NAN, 0, 0}, {0, 1, 0}}}}));
  const std::string w = read_error(p).what();
  EXPECT_NE(w.find("non-finite"), std::string::npos) << w;
}

TEST(StlErrors, TruncatedAscii) {
  const ScratchDir d;
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.triangles = {{0, 1, 2}, {1, 3, 2}};
  io::write_stl_ascii(d / "full.stl", m);
  const std::string text = read_file(d / "full.stl");
  write_file(d / "cut.stl", text.substr(0, text.find("endloop", text.find("endloop") + 1)));
  const std::string w = read_error(d / "cut.stl").what();
  EXPECT_NE(w.find("line 14"), std::string::npos) << w;
  EXPECT_NE(w.find("expected 'endloop', found end of file"), std::string::npos) << w;
}

TEST(StlErrors, CorruptAsciiNumber) {
  const ScratchDir dir;
  const fs::path p = dir / "bad_number.stl";
  write_file(p,
             "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 zero\nvertex 0 1 0\n"
             "endloop\nendfacet\nendsolid x\n");
  const auto e = read_error(p);
  const std::string w = e.what();
  EXPECT_EQ(e.file, p.string());
  EXPECT_NE(w.find("line 5: expected a finite number, found 'zero'"), std::string::npos) << w;
}

TEST(StlErrors, GarbageIsNeitherFormat) {
  const ScratchDir dir;
  const fs::path p = dir / "garbage.stl";
  std::string bytes(300, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 7919u) & 0xFFu);
  write_file(p, bytes);
  const std::string w = read_error(p).what();
  EXPECT_NE(w.find("not a valid binary STL"), std::string::npos) << w;
}
