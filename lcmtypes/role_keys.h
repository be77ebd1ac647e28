#pragma once
/// @file
/// Role keys: the Ed25519 key pairs of the roles others must trust (the learner, whose
/// weights and status every actor follows, the coordinator, whose jobs and stages they
/// run, and the operator, whose `evolve stop --resume` alone lifts an emergency stop). A run directory holds `keys/<role>.sign.key` (the secret key, mode 0600, handed
/// only to that role's process with --sign-key) and `keys/<role>.sign.pub`; every process
/// of the run finds the public keys through $EVOLVE_ROLE_KEYS_DIR, and a subscription that
/// names a role drops what that role's key did not sign. Files hold hex text. Loading is
/// thread-safe (a process-wide cache filled once).

#include <array>
#include <cstdint>
#include <string>

namespace evolve {

/// The roles whose messages are signed.
inline constexpr const char* kSignedRoles[] = {"learner", "coordinator", "operator"};

/// Writes a new key pair for `role` into `dir` (keys/ of a run directory), unless both
/// files are there already. Returns "" or the reason.
std::string WriteRoleKeyPair(const std::string& dir, const std::string& role);
/// Reads a secret key file (mode 0600, 128 hex digits) into 64 bytes.
bool LoadSigningKey(const std::string& path, std::string* secret, std::string* error);
/// Reads a public key file (64 hex digits) into 32 bytes.
bool LoadRolePublicKey(const std::string& path, std::array<uint8_t, 32>* key, std::string* error);
/// The public key of `role` from $EVOLVE_ROLE_KEYS_DIR, or nullptr when that variable is
/// not set (role signatures are then not checked). Throws std::runtime_error naming the
/// file when it is set but the key cannot be read.
const uint8_t* TrustedRoleKey(const std::string& role);

/// Creates `path` (never overwriting one) with `mode`, writes `text`, fsyncs. Returns "" or
/// the reason.
std::string WriteNewFile(const std::string& path, const std::string& text, unsigned mode);

/// Everything a new run directory needs: run.key (the shared MAC key; not with
/// `with_run_key` false, when the user gave one) and keys/ with the learner's and the
/// coordinator's and the operator's key pairs; existing files are kept (a resumed run). Returns "" or the reason.
std::string MakeRunKeys(const std::string& run_dir, bool with_run_key = true);

}  // namespace evolve
