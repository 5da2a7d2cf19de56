// The store's transitions: deduplicated submissions, idempotency keys, claims with leases, results
// recorded once, retries up to the attempt limit, cancellation, requeue after a daemon's death,
// and filters that keep user text out of the SQL.
#include "store/sqlite_store.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "store/campaign_expansion.h"

namespace pdsfem::service {
namespace {

using nlohmann::json;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("pdsfem-store-" + std::to_string(::getpid()) + "-" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    Result<std::unique_ptr<JobStore>> s = JobStore::open((dir_ / "db.sqlite").string());
    ASSERT_TRUE(s) << s.status().to_string();
    store_ = std::move(s.value());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::vector<ExpandedJob> jobs(std::initializer_list<double> velocities) {
    json v = json::array();
    for (double x : velocities) v.push_back(x);
    json doc = {
        {"name", "t"},
        {"base",
         json::parse(R"({"plate":{"size":[4e-5,3e-5,2e-5]},"mesh":{"fine_spacing":2e-6,"coarse_spacing":4e-6}})")},
        {"groups", json::array({json{{"grid", {{"impactor.velocity", v}}}}})}};
    Result<ExpandedCampaign> c = expand_campaign(doc);
    EXPECT_TRUE(c) << c.status().to_string();
    return c->jobs;
  }

  SubmitOutcome submit(const std::vector<ExpandedJob>& j, const std::string& key = "", const std::string& hash = "h",
                       int max_attempts = 3) {
    Result<SubmitOutcome> out = store_->submit({"t", "{}", key, hash, max_attempts, hash}, j);
    EXPECT_TRUE(out) << out.status().to_string();
    return out.value();
  }

  std::string state(std::int64_t job) { return (*store_->job(job).value())["state"]; }

  std::filesystem::path dir_;
  std::unique_ptr<JobStore> store_;
};

TEST_F(StoreTest, ResubmittedPointsReuseTheirJobs) {
  SubmitOutcome a = submit(jobs({100, 200}));
  SubmitOutcome b = submit(jobs({200, 300}));
  EXPECT_EQ(a.jobs_new, 2);
  EXPECT_EQ(b.jobs_new, 1);
  EXPECT_EQ(b.jobs_reused, 1);
  EXPECT_EQ(store_->state_counts().value()["jobs"]["QUEUED"], 3);
  EXPECT_EQ((*store_->campaign(b.campaign_id).value())["jobs"], 2);
}

TEST_F(StoreTest, IdempotencyKeyReplaysTheSameCampaignAndRefusesADifferentBody) {
  SubmitOutcome a = submit(jobs({100}), "k1", "hash-a");
  SubmitOutcome replay = submit(jobs({100}), "k1", "hash-a");
  SubmitOutcome other = submit(jobs({200}), "k1", "hash-b");
  EXPECT_TRUE(a.created);
  EXPECT_FALSE(replay.created);
  EXPECT_EQ(replay.campaign_id, a.campaign_id);
  EXPECT_TRUE(other.conflict);
  EXPECT_EQ(store_->list_campaigns(10, 0).value()["campaigns"].size(), 1u);
}

TEST_F(StoreTest, ResultIsRecordedOnceAndCompletesTheJob) {
  submit(jobs({100}));
  std::optional<Claim> c = store_->claim_next("me", 30, "local").value();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->attempt_number, 1);
  ASSERT_TRUE(store_->mark_started(c->attempt_id, "42:7", "/tmp/x", "fresh", true, "RUNNING"));
  EXPECT_EQ(state(c->job_id), "RUNNING");
  json r = {{"peak_force", 1.5}, {"state_hash", "abc"}, {"morphology", {{"class", "cone"}}}};
  EXPECT_TRUE(store_->record_result(c->job_id, c->attempt_id, r).value());
  EXPECT_FALSE(store_->record_result(c->job_id, c->attempt_id, {{"peak_force", 9.0}}).value());
  EXPECT_EQ(state(c->job_id), "COMPLETE");
  EXPECT_EQ((*store_->job(c->job_id).value())["result"], r);
  EXPECT_FALSE(store_->claim_next("me", 30, "local").value());
}

TEST_F(StoreTest, FailedAttemptsRetryUntilTheLimitThenTheJobFailsWithTheReason) {
  submit(jobs({100}), "", "h", 2);
  for (int i = 1; i <= 2; ++i) {
    std::optional<Claim> c = store_->claim_next("me", 30, "local").value();
    ASSERT_TRUE(c);
    EXPECT_EQ(c->attempt_number, i);
    ASSERT_TRUE(store_->end_attempt(c->job_id, c->attempt_id, AttemptEnd::kFailed, 1, "exit status 1: boom"));
  }
  json job = *store_->job(1).value();
  EXPECT_EQ(job["state"], "EXECUTOR_ERROR");
  EXPECT_EQ(job["reason"], "exit status 1: boom");
  EXPECT_EQ(job["attempts"].size(), 2u);
  submit(jobs({100}));  // submitting again gives a failed point a fresh start
  EXPECT_EQ(state(1), "QUEUED");
}

TEST_F(StoreTest, CancelQueuedRunningAndCompleteJobsIsIdempotent) {
  submit(jobs({100, 200, 300}));
  std::optional<Claim> run = store_->claim_next("me", 30, "local").value();
  std::optional<Claim> done = store_->claim_next("me", 30, "local").value();
  ASSERT_TRUE(store_->record_result(done->job_id, done->attempt_id, {{"peak_force", 1.0}}));
  EXPECT_EQ(store_->cancel_job(3).value().state, "CANCELED");
  EXPECT_EQ(store_->cancel_job(3).value().state, "CANCELED");
  EXPECT_EQ(store_->cancel_job(run->job_id).value().state, "CANCELING");
  EXPECT_EQ(store_->canceling_attempts().value(), std::vector<std::int64_t>{run->attempt_id});
  ASSERT_TRUE(store_->end_attempt(run->job_id, run->attempt_id, AttemptEnd::kCanceled, 3, "canceled"));
  EXPECT_EQ(state(run->job_id), "CANCELED");
  EXPECT_EQ(store_->cancel_job(done->job_id).value().state, "COMPLETE");
  EXPECT_FALSE(store_->cancel_job(99).value().found);
}

TEST_F(StoreTest, AttemptsOfADeadDaemonAreRequeuedWithoutCountingAFailure) {
  submit(jobs({100}));
  std::optional<Claim> c = store_->claim_next("old-daemon", 30, "local").value();
  ASSERT_TRUE(store_->mark_started(c->attempt_id, "4242:99", "/tmp/a1", "fresh", true, "RUNNING"));
  std::vector<StaleAttempt> stale = store_->stale_attempts("new-daemon").value();
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(stale[0].executor, "local");
  EXPECT_EQ(stale[0].handle, "4242:99");
  EXPECT_TRUE(store_->stale_attempts("old-daemon").value().empty());
  EXPECT_EQ(store_->requeue_stale("new-daemon").value(), 1);
  json job = *store_->job(c->job_id).value();
  EXPECT_EQ(job["state"], "QUEUED");
  EXPECT_EQ(job["failures"], 0);
  EXPECT_EQ(job["attempts"][0]["state"], "LOST");
  EXPECT_EQ(store_->claim_next("new-daemon", 30, "local").value()->attempt_number, 2);
  EXPECT_EQ(store_->attempt_folders(c->job_id).value(), std::vector<std::string>{"/tmp/a1"});
}

TEST_F(StoreTest, ASchedulersLiveAttemptsPassToTheNextDaemonAndTheRestAreRequeued) {
  submit(jobs({100, 200, 300}));
  std::optional<Claim> waiting = store_->claim_next("old-daemon", 30, "slurm").value();
  std::optional<Claim> running = store_->claim_next("old-daemon", 30, "slurm").value();
  std::optional<Claim> unsubmitted = store_->claim_next("old-daemon", 30, "slurm").value();
  ASSERT_TRUE(waiting && running && unsubmitted);
  ASSERT_TRUE(store_->mark_started(waiting->attempt_id, "11", "/tmp/w", "fresh", false, "PENDING"));
  ASSERT_TRUE(store_->mark_started(running->attempt_id, "12", "/tmp/r", "fresh", false, "PENDING"));
  ASSERT_TRUE(store_->set_run_phase(running->attempt_id, true, "RUNNING"));
  EXPECT_EQ((*store_->job(waiting->job_id).value())["state"], "INITIALIZING");
  json r = *store_->job(running->job_id).value();
  EXPECT_EQ(r["state"], "RUNNING");
  EXPECT_EQ(r["attempts"][0]["executor"], "slurm");
  EXPECT_EQ(r["attempts"][0]["handle"], "12");
  EXPECT_EQ(r["attempts"][0]["executor_state"], "RUNNING");
  // A requeue by the scheduler: waiting again.
  ASSERT_TRUE(store_->set_run_phase(running->attempt_id, false, "PENDING"));
  EXPECT_EQ((*store_->job(running->job_id).value())["state"], "INITIALIZING");
  ASSERT_TRUE(store_->set_run_phase(running->attempt_id, true, "RUNNING"));

  // Another executor's name adopts nothing; the scheduler's adopts the two with handles.
  EXPECT_TRUE(store_->adopt_stale("new-daemon", 30, "local").value().empty());
  std::vector<AdoptedAttempt> adopted = store_->adopt_stale("new-daemon", 30, "slurm").value();
  ASSERT_EQ(adopted.size(), 2u);
  EXPECT_EQ(adopted[0].handle, "11");
  EXPECT_FALSE(adopted[0].running);
  EXPECT_EQ(adopted[1].handle, "12");
  EXPECT_TRUE(adopted[1].running);
  EXPECT_EQ(adopted[1].folder, "/tmp/r");
  EXPECT_EQ(adopted[1].claim.job_id, running->job_id);
  // Adopted leases are the new daemon's: only the attempt that never got a handle is requeued.
  std::vector<StaleAttempt> stale = store_->stale_attempts("new-daemon").value();
  ASSERT_EQ(stale.size(), 1u);
  EXPECT_EQ(stale[0].attempt_id, unsubmitted->attempt_id);
  EXPECT_EQ(stale[0].handle, "");
  EXPECT_EQ(store_->requeue_stale("new-daemon").value(), 1);
  EXPECT_EQ((*store_->job(unsubmitted->job_id).value())["state"], "QUEUED");
  EXPECT_EQ((*store_->job(running->job_id).value())["state"], "RUNNING");
}

TEST_F(StoreTest, NoTwoLiveAttemptsShareAnExecutorsHandle) {
  submit(jobs({100, 200}));
  std::optional<Claim> a = store_->claim_next("me", 30, "slurm").value();
  std::optional<Claim> b = store_->claim_next("me", 30, "slurm").value();
  ASSERT_TRUE(store_->mark_started(a->attempt_id, "77", "/tmp/a", "fresh", false, "PENDING"));
  EXPECT_FALSE(store_->mark_started(b->attempt_id, "77", "/tmp/b", "fresh", false, "PENDING"));
  // Once the first has ended, its handle may come back (a scheduler that reuses job ids).
  ASSERT_TRUE(store_->end_attempt(a->job_id, a->attempt_id, AttemptEnd::kFailed, 1, "failed"));
  EXPECT_TRUE(store_->mark_started(b->attempt_id, "77", "/tmp/b", "fresh", false, "PENDING"));
}

TEST_F(StoreTest, FiltersSelectByParameterAndResultAndBindUserText) {
  submit(jobs({100, 200, 300}));
  for (int i = 0; i < 3; ++i) {
    std::optional<Claim> c = store_->claim_next("me", 30, "local").value();
    ASSERT_TRUE(store_->record_result(c->job_id, c->attempt_id,
                                      {{"peak_force", 0.5 * (i + 1)}, {"morphology", {{"class", "x"}}}}));
  }
  Result<Filter> f = parse_filter("impactor.velocity>=200,result.peak_force<1.4");
  ASSERT_TRUE(f) << f.status().to_string();
  std::vector<json> rows = store_->results(*f, 100).value();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["impactor.velocity"], 200.0);
  Result<Filter> injection = parse_filter("result.morphology=x' OR '1'='1");
  ASSERT_TRUE(injection);
  EXPECT_TRUE(store_->results(*injection, 100).value().empty());
  EXPECT_FALSE(parse_filter("impactor.velocity>=1;DROP TABLE jobs"));
  EXPECT_FALSE(parse_filter("1=1) OR (1=1"));
  EXPECT_FALSE(parse_filter("job.state=DONE"));
  EXPECT_FALSE(parse_filter("impactor.velocity>=100,,"));
  EXPECT_EQ(store_->results(parse_filter("campaign=1").value(), 100).value().size(), 3u);
  EXPECT_EQ(store_->state_counts().value()["jobs"]["COMPLETE"], 3);
}

TEST_F(StoreTest, ReopeningKeepsTheSchemaVersionAndTheData) {
  submit(jobs({100}));
  store_.reset();
  Result<std::unique_ptr<JobStore>> again = JobStore::open((dir_ / "db.sqlite").string());
  ASSERT_TRUE(again);
  EXPECT_EQ((*again)->state_counts().value()["jobs"]["QUEUED"], 1);
}

}  // namespace
}  // namespace pdsfem::service
