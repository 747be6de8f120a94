// The output folder of one run, held for the run's length: locked against a second run
// writing into it at the same time, and never left holding a mix of two runs' files.
#pragma once
#include <string>

namespace facet {

// The files and folders a run writes (runner, snapshots, renderer).
extern const char* const kRunOutputs[];

class OutputFolder {
 public:
  // Creates `dir` if needed and locks it (DIR/.facet-lock, released when this object goes).
  // A folder that holds an earlier run's outputs is refused, or with `replace` emptied of
  // them first; `keep` (the snapshot a restart reads) may not be among what would go.
  // Throws std::runtime_error naming the folder and what to do.
  // With `resume`, the folder must hold a checkpoint (run/checkpoint.h) and nothing goes.
  OutputFolder(const std::string& dir, bool replace, const std::string& keep = "",
               bool resume = false);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  // What `replace` deleted ("" = nothing).
  const std::string& replaced() const { return replaced_; }

 private:
  int fd_ = -1;
  std::string replaced_;
};

}  // namespace facet
