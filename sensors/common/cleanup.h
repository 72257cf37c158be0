// What a process leaves behind when a signal ends it, and what it finds of others'.
//
// On SIGINT, SIGTERM or SIGHUP (after InstallSignalCleanup), gvo runs the commands it
// registered (the cancel of a Slurm array), sends SIGTERM to the child processes and process
// groups it registered (its jobs, its users' own estimators), removes the temporary folders it
// registered (its staged outputs, tools/dataset/dataset.h DatasetStaging), and then dies of the
// same signal. The handler only writes the signal's number to a pipe; a
// thread of its own does the work, so nothing unsafe runs inside the handler.
//
// Temporary folders carry the host and the process that own them (TemporaryName): a later run
// on the same output removes those of processes on this host that no longer run, and never
// touches one whose process is alive or that another host owns.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace gvo {

// Starts the watcher thread and installs the handlers (once; later calls do nothing).
void InstallSignalCleanup();

// Registered paths are removed (recursively), and registered processes or groups signalled,
// if a signal ends the process before they are unregistered.
void RegisterTemporaryPath(const std::string& path);
void UnregisterTemporaryPath(const std::string& path);
// pid > 0: that process; pid < 0: the process group -pid.
void RegisterChild(pid_t pid);
void UnregisterChild(pid_t pid);
// A command run (to its end, 10 s at most) before the children are signalled: `scancel ID` for a
// Slurm array this process submitted and waits for.
void RegisterSignalCommand(const std::vector<std::string>& argv);
void UnregisterSignalCommand(const std::vector<std::string>& argv);

// This host's name (gethostname; "localhost" if it has none).
std::string HostName();

// "." + leaf + ".partial." + host + "." + pid: the temporary folder of `leaf`.
std::string TemporaryName(const std::string& leaf);

// A temporary folder's owner, from its name (".LEAF.partial.HOST.PID", or the older
// ".LEAF.partial.PID" of this host). False when the name is none of these.
bool ParseTemporaryName(const std::string& name, const std::string& leaf, std::string* host, pid_t* pid);

// True if the process runs on this host (kill(pid, 0) succeeds or is refused for permission).
bool ProcessAlive(pid_t pid);

// The temporary folders of `leaf` in `parent` whose process on this host no longer runs, removed;
// returns what was done to each ("removed NAME"). A ".old" sibling holds a previous output that
// its process had moved aside to commit a new one: while `parent`/`leaf` is missing it is put
// back there ("restored NAME"), else removed.
std::vector<std::string> RemoveStaleTemporaries(const std::string& parent, const std::string& leaf);

}  // namespace gvo
