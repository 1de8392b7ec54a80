# examples/: clients of a tapsim server (rest_sweep.py: Python's standard
# library over REST; grpc_client.py: gRPC). grpc_client.py imports Python
# stubs of proto/tapsim/v1/*.proto, generated here at build time into the
# build tree (<build>/examples/python/tapsim/v1/*_pb2*.py), never committed,
# with Debian's protoc and grpc_python_plugin (protobuf-compiler,
# protobuf-compiler-grpc); they run on Debian's python3-grpcio and
# python3-protobuf. Debian's python3-grpc-tools compiles the same protos
# (they use no proto3 `optional`, which its protoc 3.5 refuses): users make
# their stubs with `python3 -m grpc_tools.protoc` (README), as
# tests/integration/grpc_sweep_test.py does.
find_program(TAPSIM_GRPC_PYTHON_PLUGIN grpc_python_plugin)
set(TAPSIM_PY_STUBS_DIR ${CMAKE_CURRENT_BINARY_DIR}/python
    CACHE INTERNAL "where tapsim_python_stubs writes the Python gRPC stubs")
if(NOT TAPSIM_GRPC_PYTHON_PLUGIN)
  message(STATUS "grpc_python_plugin not found (protobuf-compiler-grpc): no Python stubs "
                 "for examples/grpc_client.py")
  return()
endif()

set(_protos)
set(_stubs)
foreach(name sweep tapsim worker_queue)
  list(APPEND _protos ${PROJECT_SOURCE_DIR}/proto/tapsim/v1/${name}.proto)
  list(APPEND _stubs ${TAPSIM_PY_STUBS_DIR}/tapsim/v1/${name}_pb2.py
                     ${TAPSIM_PY_STUBS_DIR}/tapsim/v1/${name}_pb2_grpc.py)
endforeach()
add_custom_command(
  OUTPUT ${_stubs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${TAPSIM_PY_STUBS_DIR}
  COMMAND protobuf::protoc -I ${PROJECT_SOURCE_DIR}/proto
          --python_out=${TAPSIM_PY_STUBS_DIR} --grpc_out=${TAPSIM_PY_STUBS_DIR}
          --plugin=protoc-gen-grpc=${TAPSIM_GRPC_PYTHON_PLUGIN} ${_protos}
  DEPENDS ${_protos}
  COMMENT "Python gRPC stubs of proto/tapsim/v1 (examples/grpc_client.py)"
  VERBATIM)
add_custom_target(tapsim_python_stubs ALL DEPENDS ${_stubs})
