#pragma once
// The name of a gRPC status code ("INVALID_ARGUMENT"), for the client's errors and the server's
// request log alike. Private to graspkit_serve; defined in grasp_client.cpp.
#include <string>

namespace graspkit::serve {

/// grpc::StatusCode's name; "code N" outside the 17 codes gRPC defines.
std::string StatusCodeName(int code);

}  // namespace graspkit::serve
