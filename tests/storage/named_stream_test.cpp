// Project::for_each_named_chunk: a session's named targets a chunk at a time are the targets
// named_targets gives, in its order, when names are shot again chunks later and another session's
// shots lie between; named_target_count counts them; the observations a chunk at a time.

#include "project_testing.hpp"

#include <tnav/storage/project.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace
{

using namespace tnav::storage::test_support;

struct Seen
{
  std::string name;
  tnav::Geodetic position;
  std::size_t shots = 0;
  std::vector<std::int64_t> observations;
};

std::vector<Seen> seen(std::span<const tnav::storage::TargetRow> rows, std::span<const tnav::storage::NamedTarget> named)
{
  std::vector<Seen> out;
  for (const tnav::storage::NamedTarget& t : named)
  {
    Seen s{t.name, t.estimate.fix.geodetic, t.estimate.shots, {}};
    for (const std::size_t i : t.rows)
    {
      s.observations.push_back(rows[i].observation_id);
    }
    out.push_back(std::move(s));
  }
  return out;
}

TEST_F(ProjectTest, NamedTargetsAChunkAtATimeAreTheNamedTargets)
{
  Project p = Project::create(path("p.gpkg"));
  std::vector<tnav::Sighting> s1;
  std::vector<tnav::Sighting> s2;
  for (std::size_t i = 0; i < 30000; ++i)
  {
    const auto x = static_cast<double>(i);
    // Every 7th a name of 50 shot over the whole session (each again some chunks later), the
    // others once.
    const std::string name = i % 7 == 0 ? "A" + std::to_string((i / 7) % 50) : "U" + std::to_string(i);
    s1.push_back(sighting(name, (i % 7 == 0 ? 3.0 * static_cast<double>((i / 7) % 50) : 0.011 * x),
      i % 7 == 0 ? 300 + static_cast<double>((i / 7) % 50) : 50 + 0.05 * x, 10 + 2 * i));
  }
  for (std::size_t i = 0; i < 3000; ++i)
  {
    s2.push_back(sighting("B" + std::to_string(i), 0.1 * static_cast<double>(i), 100, 11 + 2 * i));
  }
  // The two sessions' observation ids interleave, a block of each at a time.
  for (std::size_t k = 0; k < 10; ++k)
  {
    p.import(std::span(s1).subspan(k * 3000, 3000), {}, options("s1"));
    p.import(std::span(s2).subspan(k * 300, 300), {}, options("s2"));
  }
  for (const bool raw : {false, true})
  {
    for (const std::string session : {"s1", "s2"})
    {
      const std::vector<tnav::storage::TargetRow> rows = p.targets(session, raw);
      const std::vector<Seen> expected = seen(rows, tnav::storage::name_targets(rows));
      std::vector<Seen> got;
      std::size_t chunks = 0;
      p.for_each_named_chunk(session, raw, [&](auto shots, auto named) {
        for (Seen& s : seen(shots, named))
        {
          got.push_back(std::move(s));
        }
        ++chunks;
        return true;
      });
      ASSERT_EQ(got.size(), expected.size()) << session;
      EXPECT_GT(chunks, 3U) << session;
      for (std::size_t i = 0; i < got.size(); ++i)
      {
        ASSERT_EQ(got[i].name, expected[i].name) << i;
        EXPECT_EQ(got[i].shots, expected[i].shots) << got[i].name;
        EXPECT_EQ(got[i].observations, expected[i].observations) << got[i].name;
        EXPECT_EQ(got[i].position.lat, expected[i].position.lat) << got[i].name;
        EXPECT_EQ(got[i].position.lon, expected[i].position.lon) << got[i].name;
        EXPECT_EQ(got[i].position.h, expected[i].position.h) << got[i].name;
      }
      EXPECT_EQ(p.named_target_count(session), static_cast<std::int64_t>(expected.size()));
    }
  }
  // The observations a chunk at a time are the session's observations.
  for (const std::string session : {"s1", "s2"})
  {
    const std::vector<tnav::Sighting> all = p.observations(session);
    std::vector<tnav::Sighting> got;
    p.for_each_observation_chunk(session, [&](std::span<const tnav::Sighting> chunk) {
      got.insert(got.end(), chunk.begin(), chunk.end());
      return true;
    });
    ASSERT_EQ(got.size(), all.size()) << session;
    for (std::size_t i = 0; i < got.size(); ++i)
    {
      ASSERT_EQ(got[i].name, all[i].name) << i;
      EXPECT_EQ(got[i].line, all[i].line) << i;
      EXPECT_EQ(got[i].observation.time, all[i].observation.time) << i;
      EXPECT_EQ(got[i].observation.range, all[i].observation.range) << i;
    }
  }
  // Stopping after the first chunk.
  std::size_t calls = 0;
  p.for_each_named_chunk("s1", false, [&](auto, auto) { return ++calls < 1; });
  EXPECT_EQ(calls, 1U);
}

} // namespace
