#include "render/gl_context.h"

#include <gtest/gtest.h>

#include <fstream>
#include <unistd.h>

namespace mrsim::render {
namespace {

long ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

TEST(GlContext, OsmesaGivesGl45CoreOrNewer) {
  auto ctx = CreateOsmesaContext();
  const GlInfo info = QueryGlInfo(*ctx);
  EXPECT_GE(info.major * 10 + info.minor, 45) << info.version;
  EXPECT_NE(info.version.find("Core"), std::string::npos) << info.version;
  EXPECT_FALSE(info.renderer.empty());
  EXPECT_STREQ(ctx->backend(), "osmesa");
  EXPECT_NE(ctx->GetProcAddress("glCreateShader"), nullptr);
}

TEST(GlContext, TwoContextsCanBeSwitched) {
  auto a = CreateGlContext();
  auto b = CreateGlContext();
  EXPECT_GE(QueryGlInfo(*a).major, 4);
  EXPECT_GE(QueryGlInfo(*b).major, 4);
  a.reset();
  EXPECT_GE(QueryGlInfo(*b).major, 4);
}

// 100 create/destroy cycles in one process: no crash, and the resident set
// after them is close to the one after a warm-up (no per-context leak).
TEST(GlContext, CreateDestroyHundredTimesWithoutGrowth) {
  for (int i = 0; i < 10; ++i) QueryGlInfo(*CreateGlContext());
  const long before = ResidentBytes();
  for (int i = 0; i < 100; ++i) {
    auto ctx = CreateGlContext();
    ASSERT_GE(QueryGlInfo(*ctx).major, 4) << "cycle " << i;
  }
  const long after = ResidentBytes();
  EXPECT_LT(after - before, 16L << 20) << "RSS grew from " << before << " to " << after << " bytes";
}

}  // namespace
}  // namespace mrsim::render
