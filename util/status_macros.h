// Status propagation macros in the style of Abseil's internal status_macros.h.
//
//   TAPSIM_RETURN_IF_ERROR(DoThing());
//   TAPSIM_ASSIGN_OR_RETURN(auto value, ComputeValue());
#ifndef TAPSIM_UTIL_STATUS_MACROS_H_
#define TAPSIM_UTIL_STATUS_MACROS_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define TAPSIM_RETURN_IF_ERROR(expr)                 \
  do {                                               \
    const ::absl::Status tapsim_status_ = (expr);    \
    if (!tapsim_status_.ok()) return tapsim_status_; \
  } while (0)

#define TAPSIM_STATUS_CONCAT_INNER_(a, b) a##b
#define TAPSIM_STATUS_CONCAT_(a, b) TAPSIM_STATUS_CONCAT_INNER_(a, b)

#define TAPSIM_ASSIGN_OR_RETURN(lhs, expr) \
  TAPSIM_ASSIGN_OR_RETURN_IMPL_(TAPSIM_STATUS_CONCAT_(tapsim_statusor_, __LINE__), lhs, expr)

#define TAPSIM_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, expr) \
  auto statusor = (expr);                                  \
  if (!statusor.ok()) return std::move(statusor).status(); \
  lhs = std::move(statusor).value()

#endif  // TAPSIM_UTIL_STATUS_MACROS_H_
