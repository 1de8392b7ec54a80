// gRPC server reflection v1 (grpc.reflection.v1.ServerReflection) beside
// the v1alpha that Debian's grpc++ 1.51 serves: the same answers, from the
// process's generated descriptor pool, for clients that ask v1 only.
//
//   ReflectionV1Service reflection({"tapsim.v1.TapSim", ...});
//   builder.RegisterService(&reflection);
//
// Open to every caller, as v1alpha is: it describes the public contract
// (proto/), nothing of the data. Thread-safe (each stream is its own).
#ifndef TAPSIM_SERVER_GRPC_REFLECTION_SERVICE_H_
#define TAPSIM_SERVER_GRPC_REFLECTION_SERVICE_H_

#include <string>
#include <utility>
#include <vector>

#include "proto/tapsim/v1/reflection_v1.grpc.pb.h"

namespace tapsim::server {

class ReflectionV1Service final : public grpc::reflection::v1::ServerReflection::Service {
 public:
  // `services`: the fully-qualified names list_services answers.
  explicit ReflectionV1Service(std::vector<std::string> services)
      : services_(std::move(services)) {}

  grpc::Status ServerReflectionInfo(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<grpc::reflection::v1::ServerReflectionResponse,
                               grpc::reflection::v1::ServerReflectionRequest>* stream) override;

 private:
  const std::vector<std::string> services_;
};

}  // namespace tapsim::server

#endif  // TAPSIM_SERVER_GRPC_REFLECTION_SERVICE_H_
