// Messages and bags for the ingestion tests, written with the rosbag C++ API the way the
// simulator's bags are: observation / action pairs at 50 Hz and an episode result.
#pragma once

#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <rosbag/bag.h>

#include <cmath>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace adr_imitation::ingest::test_bags {

/// Writes `bytes` as the whole file at `path`.
inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

/// An observation stamped `t` (seconds) holding `data`.
inline adr_imitation::Observation observation(double t, std::vector<double> data) {
  adr_imitation::Observation msg;
  msg.header.stamp = ros::Time(t);
  msg.data = std::move(data);
  return msg;
}

/// An action answering the observation stamped `t` (header and observation_stamp both `t`).
inline adr_imitation::Action action(double t, std::vector<double> data) {
  adr_imitation::Action msg;
  msg.header.stamp = ros::Time(t);
  msg.observation_stamp = ros::Time(t);
  msg.data = std::move(data);
  return msg;
}

/// A simple sim-like bag: `steps` observation/action pairs at 50 Hz from `t0` with observation
/// dim 3 and action dim 1 (`value` * sin(k)), and an episode result at the end. A compressed
/// bag gets several chunks, as a long recording has.
inline void write_simple_bag(
    const std::string& path, int steps, double t0 = 1.0, double value = 0.1,
    rosbag::compression::CompressionType compression = rosbag::compression::Uncompressed) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  bag.setCompression(compression);
  if (compression != rosbag::compression::Uncompressed)
    bag.setChunkThreshold(4096);
  for (int k = 0; k < steps; ++k) {
    const double t = t0 + 0.02 * k;
    bag.write("/adr/observation", ros::Time(t), observation(t, {k * 0.1, 1.0 + k, -k * 0.5}));
    bag.write("/adr/action", ros::Time(t), action(t, {value * std::sin(k)}));
  }
  adr_imitation::EpisodeResult result;
  result.header.stamp = ros::Time(t0 + 0.02 * steps);
  result.episode_return = -3.0;
  result.length = steps;
  bag.write("/adr/episode_result", ros::Time(t0 + 0.02 * steps), result);
  bag.close();
}

}  // namespace adr_imitation::ingest::test_bags
