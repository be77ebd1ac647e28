#pragma once
/// @file
/// RunMain: the one error policy of every process main. The body runs inside it; a
/// UsageError (bad flags or input: the message already names the program) prints its text
/// and exits 2, any other exception prints "<program>: error: <what>" and exits 1, and the
/// body's own return value is the exit status otherwise. Called once, from main's thread.

#include <functional>
#include <string>

namespace evolve {

/// Runs `body` and maps what escapes it to an exit status as above; never throws.
int RunMain(const std::string& program, const std::function<int()>& body);

}  // namespace evolve
