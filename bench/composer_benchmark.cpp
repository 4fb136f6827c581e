// The observation composer's cost per observation (prints figures): what the policy server
// spends on each trigger before the policy runs, and bag ingestion per message.
//   - a JointState of 6 joints (position, velocity: 12 values), today's common source;
//   - a LaserScan of 360 rays reduced to 8 sectors, and kept ray by ray (sectors 0);
//   - one tf lookup (odom <- laser: a dynamic and a static transform) from a tf2::BufferCore
//     holding about 100 transforms, interpolated, past the newest one (the live case), and
//     with ingestion's gap check;
//   - the scan (8 sectors) and the tf lookup in one observation (the target: <= 20 us).
// Each case: update() of the sources with a new message (the stamps advance), then compose();
// ns per observation, the median of the repeated runs (and their min and max).
//   adr_composer_benchmark [--observations N (2000)] [--repeats R (31)]
#include <tf2/buffer_core.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "adr_imitation/ingest/data_spec.h"
#include "adr_imitation/ingest/message_types.h"
#include "adr_imitation/ingest/observation_composer.h"
#include "adr_imitation/ingest/transform_lookup.h"
#include "timing.h"

namespace {

using namespace adr_imitation;
using ingest::ObservationComposer;

ingest::DataSpec parse(const std::string& observation) {
  const ingest::DataSpecResult parsed = ingest::parse_data_spec(
      "observation:\n" + observation + "action: {topic: /a, type: std_msgs/Float64MultiArray}\n");
  if (!parsed.ok) {
    std::printf("data spec: %s\n", parsed.error.c_str());
    std::exit(1);
  }
  return parsed.spec;
}

sensor_msgs::JointState joint_state() {
  sensor_msgs::JointState msg;
  for (int j = 0; j < 6; ++j) {
    msg.name.push_back("joint_" + std::to_string(j + 1));
    msg.position.push_back(0.1 * j);
    msg.velocity.push_back(-0.05 * j);
    msg.effort.push_back(1.0);
  }
  return msg;
}

// 360 rays with the REP 117 cases a real scan has: some +inf (nothing in range), a few -inf and
// NaN
sensor_msgs::LaserScan laser_scan() {
  sensor_msgs::LaserScan msg;
  msg.range_min = 0.1f;
  msg.range_max = 12.0f;
  msg.ranges.resize(360);
  for (int i = 0; i < 360; ++i) {
    float range = 2.0f + 1.5f * std::sin(0.05f * static_cast<float>(i));
    if (i % 37 == 0)
      range = std::numeric_limits<float>::infinity();
    if (i % 91 == 5)
      range = -std::numeric_limits<float>::infinity();
    if (i % 53 == 7)
      range = std::numeric_limits<float>::quiet_NaN();
    msg.ranges[i] = range;
  }
  return msg;
}

geometry_msgs::TransformStamped transform(double stamp, const std::string& parent,
                                          const std::string& child, double x, double yaw) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time(stamp);
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = x;
  t.transform.translation.y = 0.1;
  t.transform.rotation.z = std::sin(yaw / 2);
  t.transform.rotation.w = std::cos(yaw / 2);
  return t;
}

constexpr double kTfStart = 100.0, kTfPeriod = 0.02;
constexpr int kBaseTransforms = 50;

// a robot's tf tree: odom -> base_link at 50 Hz (50 transforms), a 10-joint arm on base_link
// (5 transforms each), the laser and two cameras static: 103 transforms
void fill_buffer(tf2::BufferCore& buffer, ingest::TransformStamps& stamps) {
  for (int k = 0; k < kBaseTransforms; ++k) {
    const double t = kTfStart + kTfPeriod * k;
    const geometry_msgs::TransformStamped base =
        transform(t, "odom", "base_link", 0.01 * k, 0.02 * k);
    buffer.setTransform(base, "bench");
    stamps.add(base);
  }
  for (int joint = 0; joint < 10; ++joint) {
    const std::string parent = joint == 0 ? "base_link" : "arm_link_" + std::to_string(joint);
    for (int k = 0; k < 5; ++k) {
      const geometry_msgs::TransformStamped link = transform(
          kTfStart + 0.2 * k, parent, "arm_link_" + std::to_string(joint + 1), 0.1, 0.01 * k);
      buffer.setTransform(link, "bench");
      stamps.add(link);
    }
  }
  buffer.setTransform(transform(kTfStart, "base_link", "laser", 0.2, 0.1), "bench", true);
  buffer.setTransform(transform(kTfStart, "base_link", "camera", 0.3, 0.0), "bench", true);
  buffer.setTransform(transform(kTfStart, "camera", "camera_optical", 0.0, 1.57), "bench", true);
}

struct Figures {
  double median = 0, low = 0, high = 0;  // ns per observation
};

// `step(i)` composes observation i; the median over `repeats` runs of `observations` each
template <typename Step>
Figures measure(int observations, int repeats, Step step) {
  std::vector<double> runs;
  int i = 0;
  for (int w = 0; w < observations / 4; ++w)
    step(i++);  // warm-up: buffers at their size, caches warm
  for (int r = 0; r < repeats; ++r) {
    const double start = bench::now_seconds();
    for (int k = 0; k < observations; ++k)
      step(i++);
    runs.push_back((bench::now_seconds() - start) * 1e9 / observations);
  }
  Figures out;
  out.median = bench::percentile(runs, 0.5);
  out.low = bench::percentile(runs, 0.0);
  out.high = bench::percentile(runs, 1.0);
  return out;
}

void print(const char* name, const Figures& figures) {
  std::printf("  %-58s %9.0f ns  (min %.0f, max %.0f)\n", name, figures.median, figures.low,
              figures.high);
}

volatile double sink = 0.0;

}  // namespace

int main(int argc, char** argv) {
  int observations = 2000, repeats = 31;
  for (int a = 1; a + 1 < argc; a += 2) {
    if (std::strcmp(argv[a], "--observations") == 0)
      observations = std::atoi(argv[a + 1]);
    else if (std::strcmp(argv[a], "--repeats") == 0)
      repeats = std::atoi(argv[a + 1]);
  }
  if (observations <= 0 || repeats <= 0) {
    std::printf("usage: adr_composer_benchmark [--observations N] [--repeats R]\n");
    return 1;
  }
  std::printf("composer cost per observation: update() + compose(), median of %d runs of %d\n",
              repeats, observations);

  // today's JointState source
  {
    ObservationComposer composer(
        parse("  - {topic: /joint_states, type: sensor_msgs/JointState, joints: [joint_1, joint_2, "
              "joint_3, joint_4, joint_5, joint_6]}\n"));
    sensor_msgs::JointState msg = joint_state();
    std::vector<double> out(composer.dimension());
    print("JointState, 6 joints (12 values)", measure(observations, repeats, [&](int i) {
            const ros::Time t(1.0 + 0.001 * i);
            msg.header.stamp = t;
            msg.position[0] = 0.001 * i;
            composer.update(0, msg, t);
            composer.compose(t.toSec(), out.data());
            sink = out[0];
          }));
  }

  // the scan, by sectors and ray by ray
  sensor_msgs::LaserScan scan = laser_scan();
  for (const int sectors : {8, 0}) {
    ObservationComposer composer(parse("  - {topic: /scan, type: sensor_msgs/LaserScan, sectors: " +
                                       std::to_string(sectors) + ", dim: 360}\n"));
    std::vector<double> out(composer.dimension());
    const std::string name = "LaserScan, 360 rays, sectors " + std::to_string(sectors) + " (" +
                             std::to_string(composer.dimension()) + " values)";
    // (sectors 0: the NaN rays make it non-finite; compose() then stops at the status)
    print(name.c_str(), measure(observations, repeats, [&](int i) {
            const ros::Time t(1.0 + 0.001 * i);
            scan.header.stamp = t;
            scan.ranges[100] = 1.0f + 0.001f * static_cast<float>(i % 100);
            composer.update(0, scan, t);
            composer.compose(t.toSec(), out.data());
            sink = out[0];
          }));
  }
  {
    // without NaN rays, so that sectors 0 composes every value
    sensor_msgs::LaserScan clean = scan;
    for (float& range : clean.ranges) {
      if (std::isnan(range))
        range = 5.0f;
    }
    ObservationComposer composer(
        parse("  - {topic: /scan, type: sensor_msgs/LaserScan, sectors: 0, dim: 360}\n"));
    std::vector<double> out(composer.dimension());
    print("LaserScan, 360 rays, sectors 0, no NaN (360 values composed)",
          measure(observations, repeats, [&](int i) {
            const ros::Time t(1.0 + 0.001 * i);
            clean.header.stamp = t;
            clean.ranges[100] = 1.0f + 0.001f * static_cast<float>(i % 100);
            composer.update(0, clean, t);
            if (composer.compose(t.toSec(), out.data()) != ingest::PairStatus::kOk)
              std::abort();
            sink = out[0];
          }));
  }

  // one tf lookup from a buffer of about 100 transforms
  tf2::BufferCore buffer(ros::Duration(1e7));
  ingest::TransformStamps stamps;
  fill_buffer(buffer, stamps);
  const double newest = kTfStart + kTfPeriod * (kBaseTransforms - 1);
  const std::string tf_source =
      "  - {type: tf2_msgs/TFMessage, target_frame: odom, source_frame: laser, orientation: yaw}\n";
  {
    ObservationComposer composer(parse(tf_source));
    const ingest::ObservationSource& source = composer.source(0);
    geometry_msgs::TransformStamped found;
    std::string error;
    std::vector<double> out(composer.dimension());
    // times inside the buffer, between two transforms
    const auto inside = [&](int i) {
      return kTfStart + 0.0137 + 0.9 * ((i * 7919) % 1000) / 1000.0;
    };
    print("tf lookup odom <- laser, interpolated (5 values)",
          measure(observations, repeats, [&](int i) {
            const double t = inside(i);
            const bool ok = ingest::lookup_transform(buffer, source, t, 0.05, &found, &error);
            composer.update_transform(0, found, t, ok);
            if (composer.compose(t, out.data()) != ingest::PairStatus::kOk)
              std::abort();
            sink = out[0];
          }));
    print("tf lookup, interpolated, with ingestion's gap check",
          measure(observations, repeats, [&](int i) {
            const double t = inside(i);
            const bool ok =
                ingest::lookup_transform(buffer, source, t, 0.05, &found, &error, &stamps);
            composer.update_transform(0, found, t, ok);
            if (composer.compose(t, out.data()) != ingest::PairStatus::kOk)
              std::abort();
            sink = out[0];
          }));
    // the live case: the trigger stamped a little after the newest /tf (tf2 throws first)
    print("tf lookup, 10 ms past the newest transform (tf2 throws)",
          measure(observations, repeats, [&](int i) {
            const double t = newest + 0.01;
            const bool ok = ingest::lookup_transform(buffer, source, t, 0.05, &found, &error);
            composer.update_transform(0, found, t, ok);
            if (composer.compose(t, out.data()) != ingest::PairStatus::kOk)
              std::abort();
            sink = out[0] + i;
          }));
  }

  // the scan and the tf lookup in one observation
  {
    ObservationComposer composer(parse(
        "  - {topic: /scan, type: sensor_msgs/LaserScan, sectors: 8, dim: 360}\n" + tf_source));
    const ingest::ObservationSource& source = composer.source(1);
    geometry_msgs::TransformStamped found;
    std::string error;
    std::vector<double> out(composer.dimension());
    const auto step = [&](double t, int i, bool past) {
      scan.header.stamp = ros::Time(t);
      scan.ranges[100] = 1.0f + 0.001f * static_cast<float>(i % 100);
      composer.update(0, scan, ros::Time(t));
      const bool ok = ingest::lookup_transform(buffer, source, t, 0.05, &found, &error);
      composer.update_transform(1, found, t, ok);
      if (composer.compose(t, out.data()) != ingest::PairStatus::kOk)
        std::abort();
      sink = out[0] + (past ? 0 : 1);
    };
    print("scan (8 sectors) + tf lookup, interpolated (13 values)",
          measure(observations, repeats, [&](int i) {
            // increasing times inside the buffer (update() keeps only newer messages)
            composer.clear();
            step(kTfStart + 0.0137 + 0.9 * ((i * 7919) % 1000) / 1000.0, i, false);
          }));
    print("scan (8 sectors) + tf lookup past the newest transform",
          measure(observations, repeats, [&](int i) {
            composer.clear();
            step(newest + 0.01, i, true);
          }));
  }
  return 0;
}
