#pragma once
// What kuupvo's command-line programs share: failing with a message that names the program, and a stop requested
// by SIGINT or SIGTERM for those that run until stopped (kuupvo-feed, kuupvo-listen). kuupvod takes its signals
// its own way (daemon/signals).
#include <string>

namespace kuupvo {

/// Writes "program: message" to stderr and returns `code`, for `return fail(...)` in main().
int fail(const char* program, const std::string& message, int code = 1);

/// From now on SIGINT and SIGTERM only set the stop request (blocking calls return with EINTR).
void stop_on_sigint_and_sigterm();
/// Whether SIGINT or SIGTERM has arrived since stop_on_sigint_and_sigterm().
bool stop_requested();

}  // namespace kuupvo
