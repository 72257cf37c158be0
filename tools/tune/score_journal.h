// The memory of `gvo tune`: every (candidate, dataset) score it computed, kept on disk in the
// cache folder (CACHE/scores.jsonl, one JSON line each), so that a tune that was killed or
// stopped resumes where it was: run again with the same command, it reuses each score whose
// key matches and scores only the rest. The search is deterministic given the scores, so the
// resumed tune visits the same candidates and writes the same evaluations.csv and
// best_params.yaml as an uninterrupted one.
//
// A score's key is FNV-1a 64 over the tune's identity (the build that scores, the method or
// own estimator, the objective's length), the candidate's params text and the dataset (its
// name, the bytes of its scenario file, its seed, the evaluation's segment lengths). A failed
// score is not kept (its cause may pass). A line cut short by a kill is skipped, with a word.
#pragma once

#include <cstddef>
#include <map>
#include <string>

#include "tools/tune/evaluators.h"

namespace gvo::tools {

class ScoreJournal {
 public:
  // Reads `path` (if it exists; fresh: empties it instead). Throws std::runtime_error when the
  // file cannot be opened.
  ScoreJournal(std::string path, std::string identity, bool fresh, bool quiet);
  ScoreJournal(const ScoreJournal&) = delete;
  ScoreJournal& operator=(const ScoreJournal&) = delete;

  // An evaluator that takes each candidate whose every dataset score is in the journal from it,
  // passes the others to `inner`, and appends what `inner` scored. The journal must outlive it.
  TuneEvaluator Wrap(TuneEvaluator inner);

  size_t loaded() const { return scores_.size() - recorded_; }  // read from the file
  size_t reused() const { return reused_; }                       // served from it
  size_t recorded() const { return recorded_; }                   // appended by this run
  const std::string& path() const { return path_; }

  // The key of one candidate on one dataset.
  std::string Key(const Candidate& c, const TuneDataset& d) const;

 private:
  void Append(const std::string& key, const DatasetScore& s);

  std::string path_, identity_;
  bool quiet_ = false;
  std::map<std::string, DatasetScore> scores_;
  std::map<std::string, std::string> scenario_bytes_hash_;  // scenario file -> FNV-1a 64 of its bytes
  size_t reused_ = 0, recorded_ = 0;
};

}  // namespace gvo::tools
