#include "cli.hpp"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>

namespace
{

/// Flushes and closes standard output; a failed write or close (a full disk, /dev/full, a closed
/// descriptor, a file size limit) is an error of the command: its message, and exit 1.
int finish_standard_output(int code)
{
  errno = 0;
  std::cout.flush(); // through stdout's own fflush (the streams are synced with stdio)
  bool failed = !std::cout.good();
  int error = failed ? errno : 0;
  if (std::fflush(stdout) != 0 && error == 0)
  {
    failed = true;
    error = errno;
  }
  failed = failed || std::ferror(stdout) != 0;
  if (std::fclose(stdout) != 0 && error == 0)
  {
    failed = true;
    error = errno;
  }
  if (!failed)
  {
    return code;
  }
  // The error of the write that failed is known only when it was the last one; an earlier one's
  // errno is gone by now.
  std::cerr << "tnav: error: writing the standard output failed, so the output is cut short: "
            << (error != 0 ? std::string(std::strerror(error)) : std::string("a full disk, a file size limit or a closed output"))
            << " (expected room to write it all)\n";
  return code == 0 ? 1 : code;
}

} // namespace

int main(int argc, char** argv)
{
  // A file size limit (ulimit -f) then fails the write with EFBIG, which is reported, instead of
  // killing the process part way.
  std::signal(SIGXFSZ, SIG_IGN);
  return finish_standard_output(tnav::app::run(argc, argv));
}
