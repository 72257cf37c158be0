// One process at a time on an output folder.
//
// OutputLock takes an advisory lock (flock) on the hidden file ".LEAF.lock" beside the output
// folder LEAF, and gives it back when it is destroyed (the file is removed then). A second gvo
// that asks for the same output while the first holds it is refused at once, with the holder's
// process and host, so two runs on one --out never mix their files.
//
// - The lock belongs to the open file. The runners hand it to the jobs they start (the pool's
//   `gvo job` processes, GNU parallel and its jobs; HeldOutputLockFds), and nothing else
//   inherits it: it holds until the last job ends, even when the runner itself was killed (a
//   sweep's jobs that still run are not run twice beside them), and a helper that a user's
//   estimator leaves behind never keeps an output locked.
// - A process that dies leaves the file but not the lock; the next one takes it.
// - Removing the file on release cannot let two processes in: a taker checks, once it holds
//   the lock, that the path still names the file it locked, and starts again if not.
// - flock works across the hosts of an NFS v4 mount (Linux maps it onto NFS byte-range locks).
#pragma once

#include <string>
#include <vector>

namespace gvo {

class OutputLock {
 public:
  // Locks the output `dir` (it need not exist; its parent is made). Throws InputError when another
  // process holds it ("DIR: in use by gvo pid N on HOST (since ...)") and std::runtime_error when
  // the lock file cannot be made.
  explicit OutputLock(const std::string& dir);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  // The lock file's path.
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

// The descriptors of the locks this process holds, for a child that must hold them too (the file
// is opened close-on-exec: posix_spawn_file_actions_adddup2(fd, fd) passes it on).
std::vector<int> HeldOutputLockFds();

// The lock file of an output folder: PARENT/.LEAF.lock ("out/run/" names the folder out/run).
std::string OutputLockPath(const std::string& dir);

}  // namespace gvo
