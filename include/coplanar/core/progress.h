#pragma once
// Progress and warnings on stderr. Progress lines are rate-limited and
// rewritten in place on a terminal; --quiet silences progress, not errors.
#include <chrono>
#include <string>

namespace coplanar {

void SetQuiet(bool quiet);
bool IsQuiet();
// "warning: MESSAGE" on stderr (shown even when quiet).
void Warn(const std::string& message);
// An informational line on stderr, hidden when quiet.
void Info(const std::string& message);

class Progress {
 public:
  // total <= 0 when unknown.
  Progress(std::string stage, long total);
  ~Progress();
  void Update(long done);
  void Finish();

 private:
  std::string stage_;
  long total_;
  long done_ = 0;
  std::chrono::steady_clock::time_point start_, last_;
  bool finished_ = false;
  bool printed_ = false;
};

}  // namespace coplanar
