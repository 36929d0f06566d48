#include "offline/export/signing_key.h"

#include <sodium.h>

#include <stdexcept>
#include <string>

#include "offline/common/atomic_file.h"

namespace acas::offline {
namespace {

void init_crypto() {
  if (!blob::crypto_init()) {
    throw std::runtime_error("libsodium failed to initialise");
  }
}

std::string to_hex(std::span<const std::uint8_t> bytes) {
  std::string hex(bytes.size() * 2 + 1, '\0');
  sodium_bin2hex(hex.data(), hex.size(), bytes.data(), bytes.size());
  hex.pop_back();
  return hex + "\n";
}

template <std::size_t N>
std::array<std::uint8_t, N> from_hex_file(const std::filesystem::path& path, const char* what) {
  const auto bytes = read_file(path);
  std::string text(bytes.begin(), bytes.end());
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back())) != 0) {
    text.pop_back();
  }
  std::array<std::uint8_t, N> out{};
  std::size_t decoded = 0;
  if (text.size() != 2 * N ||
      sodium_hex2bin(out.data(), N, text.data(), text.size(), nullptr, &decoded, nullptr) != 0 ||
      decoded != N) {
    throw std::runtime_error(path.string() + ": not " + what + " (expected " +
                             std::to_string(2 * N) + " hex digits; make one with `acas keygen`)");
  }
  return out;
}

}  // namespace

SigningKey generate_signing_key() {
  init_crypto();
  SigningKey key;
  crypto_sign_keypair(key.public_key.bytes.data(), key.secret.data());
  return key;
}

void write_key_files(const SigningKey& key, const std::filesystem::path& prefix) {
  const std::filesystem::path secret = prefix.string() + ".key";
  const std::filesystem::path pub = prefix.string() + ".pub";
  if (std::filesystem::exists(secret)) {
    throw std::runtime_error(secret.string() +
                             " exists; refusing to overwrite a signing key (choose another -o)");
  }
  write_file_atomically(pub, to_hex(key.public_key.bytes));
  write_file_atomically(secret, to_hex(key.secret), 0600);
}

SigningKey read_signing_key(const std::filesystem::path& path) {
  init_crypto();
  SigningKey key;
  key.secret = from_hex_file<64>(path, "an Ed25519 secret key");
  crypto_sign_ed25519_sk_to_pk(key.public_key.bytes.data(), key.secret.data());
  return key;
}

blob::PublicKey read_public_key(const std::filesystem::path& path) {
  blob::PublicKey key;
  key.bytes = from_hex_file<blob::kPublicKeyBytes>(path, "an Ed25519 public key");
  return key;
}

}  // namespace acas::offline
