# The Python client's stubs, generated at build time by protoc and Debian's grpc_python_plugin
# into <build>/clients/python (graspkit/v1/grasp_service_pb2*.py); detect.py finds them there.
set(_proto ${PROJECT_SOURCE_DIR}/proto/graspkit/v1/grasp_service.proto)
set(_out ${CMAKE_CURRENT_BINARY_DIR})
set(_py ${_out}/graspkit/v1/grasp_service_pb2.py ${_out}/graspkit/v1/grasp_service_pb2_grpc.py)
add_custom_command(OUTPUT ${_py}
  COMMAND protobuf::protoc -I ${PROJECT_SOURCE_DIR}/proto --python_out=${_out} --grpc_python_out=${_out}
          --plugin=protoc-gen-grpc_python=${GRASPKIT_GRPC_PYTHON_PLUGIN} ${_proto}
  DEPENDS ${_proto}
  COMMENT "protoc: Python stubs of graspkit/v1/grasp_service.proto")
add_custom_target(graspkit_python_stubs ALL DEPENDS ${_py})
