// Which model's domain applies, from ModelStatus: which statuses carry one
// (finite, min <= max, not all zeros; min == max allowed), which server's
// domain applies (the predictor's last, else any ready one), and that a
// domain is handed out again only when the server or its model changes.
#include "model_client/model_domain.h"

#include <gtest/gtest.h>

#include <limits>

namespace rockex::model_client {
namespace {

ModelStatusSample Status(const std::string& server, const std::string& model, double lo, double hi) {
  ModelStatusSample s;
  s.server_id = server;
  s.model_id = model;
  s.ready = true;
  for (std::size_t i = 0; i < 8; ++i) {
    s.input_min[i] = lo + 0.01 * static_cast<double>(i);
    s.input_max[i] = hi + 0.01 * static_cast<double>(i);
  }
  return s;
}

TEST(ModelDomain, WhichStatusesCarryADomain) {
  const auto d = DomainOf(Status("a", "m", -0.1, 0.3));
  ASSERT_TRUE(d);
  EXPECT_DOUBLE_EQ(d->min(0), -0.1);
  EXPECT_DOUBLE_EQ(d->max(4), 0.34);
  ModelStatusSample zeros;
  zeros.ready = true;
  EXPECT_FALSE(DomainOf(zeros)) << "an older server publishes all zeros";
  ModelStatusSample nan = Status("a", "m", -0.1, 0.3);
  nan.input_max[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(DomainOf(nan));
  ModelStatusSample inverted = Status("a", "m", -0.1, 0.3);
  inverted.input_min[1] = 1.0;
  EXPECT_FALSE(DomainOf(inverted));
  ModelStatusSample constant = Status("a", "m", -0.1, 0.3);
  constant.input_min[4] = constant.input_max[4] = 0.15;  // one rock length
  EXPECT_TRUE(DomainOf(constant));
  ModelStatusSample beyond = Status("a", "m", -0.1, 0.3);
  beyond.input_min[6] = 5.0;  // command inputs (5..7) are not the state's domain
  EXPECT_TRUE(DomainOf(beyond));
}

TEST(ModelDomain, TheLastServersDomainAppliesAndChangesWithItsModel) {
  ModelDomainTracker t;
  EXPECT_FALSE(t.Next(""));
  ModelStatusSample not_ready = Status("a", "m1", -0.1, 0.3);
  not_ready.ready = false;
  EXPECT_TRUE(t.Offer(not_ready));
  EXPECT_FALSE(t.Next("")) << "a server that is not ready has no domain";
  EXPECT_TRUE(t.Offer(Status("a", "m1", -0.1, 0.3)));
  EXPECT_TRUE(t.Offer(Status("b", "m2", -0.2, 0.2)));
  auto d = t.Next("");  // before any call: any ready server (the first)
  ASSERT_TRUE(d);
  EXPECT_DOUBLE_EQ(d->min(0), -0.1);
  EXPECT_EQ(t.applied_key(), "a/m1");
  EXPECT_FALSE(t.Next("a")) << "the same domain is not handed out twice";
  d = t.Next("b");
  ASSERT_TRUE(d);
  EXPECT_DOUBLE_EQ(d->min(0), -0.2);
  EXPECT_TRUE(t.Offer(Status("b", "m3", -0.5, 0.5)));  // b swapped models
  d = t.Next("b");
  ASSERT_TRUE(d);
  EXPECT_DOUBLE_EQ(d->max(0), 0.5);
  EXPECT_EQ(t.applied_key(), "b/m3");
  ModelStatusSample none;
  none.server_id = "c";
  none.ready = true;
  EXPECT_FALSE(t.Offer(none));
  EXPECT_TRUE(t.warn_about("c"));
  EXPECT_FALSE(t.warn_about("c")) << "warned once per server";
}

// NextStatus hands out the whole status (all eight input ranges, for the
// estimator's lambda_r and dL_b), under the same rule as Next.
TEST(ModelDomain, NextStatusIsTheStatusWhoseDomainApplies) {
  ModelDomainTracker t;
  EXPECT_FALSE(t.NextStatus(""));
  EXPECT_TRUE(t.Offer(Status("a", "m1", -0.1, 0.3)));
  auto s = t.NextStatus("a");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->server_id, "a");
  EXPECT_DOUBLE_EQ(s->input_max[6], 0.36);
  EXPECT_FALSE(t.NextStatus("a"));
  EXPECT_FALSE(t.Next("a")) << "one applied key for both views";
  EXPECT_TRUE(t.Offer(Status("a", "m2", -0.1, 0.4)));  // hot swap
  s = t.NextStatus("a");
  ASSERT_TRUE(s);
  EXPECT_EQ(s->model_id, "m2");
  EXPECT_DOUBLE_EQ(s->input_max[4], 0.44);
}

}  // namespace
}  // namespace rockex::model_client
