// tools/tune/score_journal.h with a counting evaluator: what is asked twice is scored once, the
// keys tell candidates, datasets and tunes apart, a journal survives its process, a cut line is
// skipped, failures are not kept and fresh forgets.
#include "tools/tune/score_journal.h"

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sensors/common/atomic_file.h"
#include "tests/testing/scratch.h"

namespace gvo::tools {
namespace {

class ScoreJournalTest : public testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    for (int k = 0; k < 2; ++k) {
      TuneDataset d;
      d.scenario = Write("s" + std::to_string(k) + ".yaml", "name: s" + std::to_string(k) + "\n");
      d.name = "s" + std::to_string(k) + "_seed1";
      d.seed = 1;
      d.evaluation.segment_lengths_m = {50};
      data_.push_back(d);
    }
  }
  // Scores candidate c on dataset d as c.params_yaml's length + d's index; "fail" fails.
  TuneEvaluator Counting() {
    return [this](const std::vector<Candidate>& cands, const std::vector<TuneDataset>& data) {
      std::vector<std::vector<DatasetScore>> out(cands.size(), std::vector<DatasetScore>(data.size()));
      for (size_t c = 0; c < cands.size(); ++c)
        for (size_t d = 0; d < data.size(); ++d) {
          ++calls_;
          out[c][d].ok = cands[c].params_yaml != "fail";
          const double v = static_cast<double>(cands[c].params_yaml.size()) + d + 0.1;
          if (out[c][d].ok) out[c][d].drift_m = {v, v / 3.0}, out[c][d].drift_pct = {2 * v, 2 * v / 3.0};
        }
      return out;
    };
  }
  std::vector<TuneDataset> data_;
  int calls_ = 0;
};

Candidate C(const std::string& yaml) { return Candidate{yaml, {}}; }

TEST_F(ScoreJournalTest, WhatWasScoredOnceIsNotScoredAgainEvenByAnotherProcess) {
  const std::string file = Path("scores.jsonl");
  std::vector<std::vector<DatasetScore>> first;
  {
    ScoreJournal j(file, "tune A", false, true);
    const TuneEvaluator ev = j.Wrap(Counting());
    first = ev({C("a: 1"), C("b: 22")}, data_);
    EXPECT_EQ(calls_, 4);
    ev({C("b: 22")}, data_);
    EXPECT_EQ(calls_, 4) << "a stored score was computed again";
    EXPECT_EQ(j.recorded(), 4u);
    EXPECT_EQ(j.reused(), 2u);
  }
  ScoreJournal again(file, "tune A", false, true);
  EXPECT_EQ(again.loaded(), 4u);
  const auto second = again.Wrap(Counting())({C("a: 1"), C("b: 22")}, data_);
  EXPECT_EQ(calls_, 4);
  for (size_t c = 0; c < 2; ++c)
    for (size_t d = 0; d < 2; ++d) {
      EXPECT_TRUE(second[c][d].ok);
      EXPECT_EQ(second[c][d].drift_m, first[c][d].drift_m) << "the doubles must come back bit for bit";
      EXPECT_EQ(second[c][d].drift_pct, first[c][d].drift_pct);
    }
}

TEST_F(ScoreJournalTest, KeysSeparateCandidatesDatasetsTunesAndScenarioEdits) {
  ScoreJournal a(Path("a.jsonl"), "tune A", false, true), b(Path("b.jsonl"), "tune B", false, true);
  const std::string k = a.Key(C("x: 1"), data_[0]);
  EXPECT_NE(k, a.Key(C("x: 2"), data_[0]));
  EXPECT_NE(k, a.Key(C("x: 1"), data_[1]));
  EXPECT_NE(k, b.Key(C("x: 1"), data_[0]));
  TuneDataset other_seed = data_[0];
  other_seed.seed = 2;
  EXPECT_NE(k, a.Key(C("x: 1"), other_seed));
  TuneDataset other_length = data_[0];
  other_length.evaluation.segment_lengths_m = {25};
  EXPECT_NE(k, a.Key(C("x: 1"), other_length));
  Write("s0.yaml", "name: s0\n# edited\n");
  EXPECT_NE(k, a.Key(C("x: 1"), data_[0]));
}

TEST_F(ScoreJournalTest, ACutLineIsSkippedFailuresAreNotKeptAndFreshForgets) {
  const std::string file = Path("scores.jsonl");
  {
    ScoreJournal j(file, "t", false, true);
    j.Wrap(Counting())({C("a"), C("fail")}, data_);
    EXPECT_EQ(j.recorded(), 2u) << "a failed score was kept";
  }
  std::string text = ReadFileOrThrow(file);
  text += text.substr(0, text.size() / 3);  // a third line cut short
  text += "\n[1, 2]\n";                     // and one of another shape
  WriteFileAtomically(file, text);
  {
    ScoreJournal j(file, "t", false, true);
    EXPECT_EQ(j.loaded(), 2u);
    j.Wrap(Counting())({C("a")}, data_);
    EXPECT_EQ(calls_, 4);
  }
  ScoreJournal fresh(file, "t", true, true);
  EXPECT_EQ(fresh.loaded(), 0u);
  EXPECT_EQ(ReadFileOrThrow(file), "");
  fresh.Wrap(Counting())({C("a")}, data_);
  EXPECT_EQ(calls_, 6);
}

}  // namespace
}  // namespace gvo::tools
