// The episode farm without MPI (threads of one process) and its byte codec.
// The MPI backend runs under mpirun in episode_farm_mpi_test.cc.
#include "experiments/episode_farm.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <thread>

#include "experiments/plan_problem.h"

namespace mrsim::experiments {
namespace {

TEST(EpisodeFarm, ThreadsReturnEveryItemInItemOrder) {
  EpisodeFarm farm(false, 3);
  EXPECT_EQ(farm.rank(), 0);
  EXPECT_EQ(farm.ranks(), 1);
  EXPECT_TRUE(farm.root());
  std::atomic<int> bad_worker{0};
  const std::vector<std::string> r = farm.Map(50, [&](long i, int worker) {
    if (worker < 0 || worker >= 3) ++bad_worker;
    std::this_thread::yield();
    return "item " + std::to_string(i);
  });
  ASSERT_EQ(r.size(), 50u);
  for (long i = 0; i < 50; ++i) EXPECT_EQ(r[i], "item " + std::to_string(i));
  EXPECT_EQ(bad_worker.load(), 0);
  EXPECT_TRUE(farm.Map(0, [](long, int) { return std::string("x"); }).empty());
  EXPECT_EQ(farm.stats().calls, 2);
  EXPECT_EQ(farm.stats().items, 50);
  EXPECT_EQ(farm.stats().local_items, 50);
  EXPECT_EQ(farm.stats().bytes_sent, 0u);  // nothing leaves a one-rank farm
  EXPECT_EQ(farm.Broadcast("only rank"), "only rank");
}

TEST(EpisodeFarm, MapDoublesKeepsEveryBit) {
  EpisodeFarm farm(false, 2);
  const double values[] = {0.1, -0.0, 1e-310, std::numeric_limits<double>::infinity(), 3.0};
  const std::vector<double> r = farm.MapDoubles(5, [&](long i, int) { return values[i]; });
  ASSERT_EQ(r.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(std::memcmp(&r[i], &values[i], sizeof(double)), 0) << i;
  EXPECT_TRUE(std::signbit(r[1]));
}

TEST(EpisodeFarm, RethrowsTheLowestFailingItem) {
  EpisodeFarm farm(false, 2);
  try {
    farm.Map(20, [](long i, int) -> std::string {
      if (i == 7 || i == 13) throw std::runtime_error("item " + std::to_string(i));
      return "";
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "item 7");
  }
}

TEST(EpisodeFarm, RefusesZeroJobsAndMpiWithoutMpi) {
  EXPECT_THROW(EpisodeFarm(false, 0), InputError);
  if (!FarmHasMpi()) {
    try {
      EpisodeFarm farm(true, 1);
      FAIL() << "no exception";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("built without MPI"), std::string::npos) << e.what();
    }
  }
}

TEST(FarmCodec, ReadsBackWhatWasWrittenAndRefusesShortBytes) {
  FarmWriter w;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double xs[] = {1.5, -2.25, nan};
  w.Double(-0.0);
  w.Int(-42);
  w.Doubles(xs, 3);
  w.Text(std::string("a\0b", 3));
  w.Doubles(nullptr, 0);
  // 8 + 8 + (8 + 24) + (8 + 3) + 8 bytes.
  EXPECT_EQ(w.bytes().size(), 67u);
  FarmReader in(w.bytes());
  const double z = in.Double();
  EXPECT_EQ(z, 0.0);
  EXPECT_TRUE(std::signbit(z));
  EXPECT_EQ(in.Int(), -42);
  const std::vector<double> v = in.Doubles();
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], 1.5);
  EXPECT_EQ(v[1], -2.25);
  EXPECT_TRUE(std::isnan(v[2]));
  EXPECT_EQ(in.Text(), std::string("a\0b", 3));
  EXPECT_TRUE(in.Doubles().empty());
  EXPECT_THROW(in.Double(), std::runtime_error);
  // A length that promises more than the bytes hold.
  FarmWriter liar;
  liar.Int(5);
  liar.Double(1.0);
  FarmReader short_in(liar.bytes());
  EXPECT_THROW(short_in.Doubles(), std::runtime_error);
}

}  // namespace
}  // namespace mrsim::experiments
