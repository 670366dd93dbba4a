// Every world in worlds/ loads in libsdformat (Gazebo's parser) without
// errors. Skipped when libsdformat12 is not installed (see the Makefile).
#include <gtest/gtest.h>

#include <filesystem>

#ifdef MRSIM_HAVE_SDFORMAT
#include <sdf/sdf.hh>
#endif

namespace {

namespace fs = std::filesystem;

TEST(SdformatCompat, EveryShippedWorldLoadsWithoutErrors) {
#ifndef MRSIM_HAVE_SDFORMAT
  GTEST_SKIP() << "libsdformat12 not installed (apt-get install libsdformat-dev)";
#else
  int worlds = 0;
  for (const auto& e : fs::directory_iterator(MRSIM_SOURCE_DIR "/worlds")) {
    if (e.path().extension() != ".world") continue;
    ++worlds;
    sdf::ParserConfig config;
    // Include URIs are relative to the world file, as mrsim resolves them.
    const fs::path dir = e.path().parent_path();
    config.SetFindCallback([dir](const std::string& uri) { return (dir / uri).lexically_normal().string(); });
    sdf::Root root;
    const sdf::Errors errors = root.Load(e.path().string(), config);
    for (const auto& err : errors) ADD_FAILURE() << e.path() << ": " << err.Message();
    ASSERT_EQ(root.WorldCount(), 1u) << e.path();
    EXPECT_GT(root.WorldByIndex(0)->ModelCount(), 1u) << e.path();
  }
  EXPECT_GE(worlds, 2);
#endif
}

}  // namespace
