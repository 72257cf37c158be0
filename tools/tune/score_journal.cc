#include "tools/tune/score_journal.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sensors/common/atomic_file.h"
#include "sensors/common/rng.h"
#include "tools/batch/jobs.h"

namespace gvo::tools {

namespace {

bool ParseLine(const std::string& line, std::string* key, DatasetScore* s) {
  try {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (!j.is_object() || !j.contains("key") || !j["key"].is_string()) return false;
    *key = j["key"].get<std::string>();
    s->ok = true;
    for (const char* field : {"drift_m", "drift_pct"}) {
      if (!j.contains(field) || !j[field].is_array()) return false;
      std::vector<double>& v = std::string(field) == "drift_m" ? s->drift_m : s->drift_pct;
      for (const auto& x : j[field]) {
        if (!x.is_number() || !std::isfinite(x.get<double>())) return false;
        v.push_back(x.get<double>());
      }
    }
    return s->drift_m.size() == s->drift_pct.size();
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

}  // namespace

ScoreJournal::ScoreJournal(std::string path, std::string identity, bool fresh, bool quiet)
    : path_(std::move(path)), identity_(std::move(identity)), quiet_(quiet) {
  if (fresh) {
    WriteFileAtomically(path_, "");
    return;
  }
  std::string text;
  try {
    text = ReadFileOrThrow(path_);
  } catch (const std::exception&) {
  }
  // a last line cut short by a kill goes: the next append must start a line of its own
  if (!text.empty() && text.back() != '\n') {
    text.erase(text.find_last_of('\n') == std::string::npos ? 0 : text.find_last_of('\n') + 1);
    WriteFileAtomically(path_, text);
  }
  std::istringstream in(text);
  std::string line;
  size_t line_no = 0, skipped = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::string key;
    DatasetScore s;
    if (ParseLine(line, &key, &s)) scores_[key] = s;
    else ++skipped;
  }
  if (skipped && !quiet_)
    std::fprintf(stderr, "gvo tune: %s: %zu lines do not read (cut short by a kill?); their scores are computed again\n",
                 path_.c_str(), skipped);
}

std::string ScoreJournal::Key(const Candidate& c, const TuneDataset& d) const {
  std::string text = "gvo-tune-score-1";
  AppendHashField(&text, identity_);
  AppendHashField(&text, c.params_yaml);
  AppendHashField(&text, d.name);
  AppendHashField(&text, std::to_string(d.seed));
  std::string bytes;
  try {
    bytes = Fnv1a64Hex(ReadFileOrThrow(d.scenario));
  } catch (const std::exception&) {
    bytes = "<unreadable>";
  }
  AppendHashField(&text, bytes);
  std::string lengths;
  for (double L : d.evaluation.segment_lengths_m) lengths += std::to_string(L) + ",";
  AppendHashField(&text, lengths);
  return Fnv1a64Hex(text);
}

void ScoreJournal::Append(const std::string& key, const DatasetScore& s) {
  const nlohmann::json j = {{"key", key}, {"drift_m", s.drift_m}, {"drift_pct", s.drift_pct}};
  const std::string line = j.dump() + "\n";
  FILE* f = std::fopen(path_.c_str(), "a");
  if (!f) throw std::runtime_error(path_ + ": cannot append to the tune's score journal");
  // one write per line: a kill leaves at most the last line cut short, which the reader skips
  const bool ok = std::fwrite(line.data(), 1, line.size(), f) == line.size();
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error(path_ + ": a write to the tune's score journal failed");
  scores_[key] = s;
  ++recorded_;
}

TuneEvaluator ScoreJournal::Wrap(TuneEvaluator inner) {
  return [this, inner](const std::vector<Candidate>& cands, const std::vector<TuneDataset>& data) {
    std::vector<std::vector<DatasetScore>> out(cands.size(), std::vector<DatasetScore>(data.size()));
    std::vector<std::vector<std::string>> keys(cands.size());
    std::vector<Candidate> todo;
    std::vector<size_t> todo_index;
    for (size_t c = 0; c < cands.size(); ++c) {
      bool all = true;
      for (size_t d = 0; d < data.size(); ++d) {
        keys[c].push_back(Key(cands[c], data[d]));
        const auto it = scores_.find(keys[c].back());
        if (it != scores_.end()) out[c][d] = it->second;
        else all = false;
      }
      if (all) {
        reused_ += data.size();
      } else {
        todo.push_back(cands[c]);
        todo_index.push_back(c);
      }
    }
    if (todo.empty()) return out;
    const std::vector<std::vector<DatasetScore>> fresh = inner(todo, data);
    for (size_t i = 0; i < todo.size(); ++i)
      for (size_t d = 0; d < data.size(); ++d) {
        out[todo_index[i]][d] = fresh[i][d];
        if (fresh[i][d].ok) Append(keys[todo_index[i]][d], fresh[i][d]);
      }
    return out;
  };
}

}  // namespace gvo::tools
