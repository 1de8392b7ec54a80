// TokenStore: the server's access tokens, as `tapsim-server token create`
// makes them and every authenticated call looks them up. Only a hash of each
// token's secret is stored (the token itself is shown once, to its creator);
// the id in front of the secret finds the row, and the caller compares the
// hashes in constant time (server/auth.h).
#ifndef TAPSIM_SERVER_STORE_TOKEN_STORE_H_
#define TAPSIM_SERVER_STORE_TOKEN_STORE_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace tapsim::store {

struct TokenRecord {
  int64_t id = 0;
  std::string user;
  int role = 0;              // server/auth.h's Role, as stored
  std::string secret_hash;   // hex SHA-256 of the token's secret
  absl::Time created = absl::InfinitePast();
  std::optional<absl::Time> revoked;  // set once revoked; a revoked token is refused
};

class TokenStore {
 public:
  virtual ~TokenStore() = default;

  // A new token's row; returns its id.
  virtual absl::StatusOr<int64_t> CreateToken(absl::string_view user, int role,
                                              absl::string_view secret_hash, absl::Time now) = 0;
  // Every token, revoked ones too, by id.
  virtual absl::StatusOr<std::vector<TokenRecord>> ListTokens() = 0;
  // NOT_FOUND for no such id.
  virtual absl::StatusOr<TokenRecord> GetToken(int64_t id) = 0;
  // Marks it revoked (from now on refused). NOT_FOUND for no such id;
  // revoking twice keeps the first time.
  virtual absl::Status RevokeToken(int64_t id, absl::Time now) = 0;
};

}  // namespace tapsim::store

#endif  // TAPSIM_SERVER_STORE_TOKEN_STORE_H_
