// The policy server's observation source from a data spec: a spec that does not parse is
// refused with the parser's message once ("data spec: ...", not "data spec: data spec: ..."),
// and a trigger topic outside the spec is named. Neither needs a roscore: both are refused
// before anything subscribes.
#include <gtest/gtest.h>

#include <string>

#include "adr_imitation/ros/policy_server_input.h"

namespace adr_imitation::ros_serve {
namespace {

TEST(DataSpecInput, ABadSpecIsRefusedWithTheParsersMessage) {
  std::string error;
  EXPECT_EQ(make_data_spec_input("observation: []\naction: {topic: /a, type: adr_imitation/Action}",
                                 "", 1, &error),
            nullptr);
  EXPECT_EQ(error, "data spec: observation: must be a non-empty list of sources");
  error.clear();
  EXPECT_EQ(make_data_spec_input("observation: [\n", "", 1, &error), nullptr);
  EXPECT_EQ(error.rfind("data spec: invalid YAML", 0), 0u) << error;
  EXPECT_EQ(error.find("data spec: data spec"), std::string::npos) << error;
}

TEST(DataSpecInput, ATriggerTopicOutsideTheSpecIsNamed) {
  std::string error;
  EXPECT_EQ(make_data_spec_input("observation:\n  - {topic: /o, type: adr_imitation/Observation}\n"
                                 "action: {topic: /a, type: adr_imitation/Action}",
                                 "/other", 1, &error),
            nullptr);
  EXPECT_EQ(error, "~trigger_topic '/other' is not an observation source of the data spec");
}

}  // namespace
}  // namespace adr_imitation::ros_serve
