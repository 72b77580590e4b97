# The etcd v3 gRPC API for the etcd storage engine (docs/store.md, "Storage engines").
# Debian ships etcd's .proto files in the Go source trees of golang-etcd-server-dev,
# golang-github-gogo-protobuf-dev and golang-github-grpc-ecosystem-grpc-gateway-dev;
# they are copied under an etcd/ prefix in the build tree (their imports name
# "etcd/mvcc/mvccpb/kv.proto") and compiled at build time, as the IDL is. Nothing
# generated is committed. Without them (or gRPC) the etcd engine is not built,
# CDEMO_HAVE_ETCD is OFF, and its tests skip with the reason.
set(CDEMO_GOCODE /usr/share/gocode/src CACHE PATH "root of Debian's Go source trees")
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(CDEMO_GRPCPP QUIET IMPORTED_TARGET grpc++)
  pkg_check_modules(CDEMO_PROTOBUF QUIET IMPORTED_TARGET protobuf)
endif()
find_program(CDEMO_PROTOC protoc)
find_program(CDEMO_GRPC_CPP_PLUGIN grpc_cpp_plugin)
find_program(CDEMO_ETCD_SERVER etcd)
set(_etcd_src ${CDEMO_GOCODE}/go.etcd.io/etcd)
set(_gogo ${CDEMO_GOCODE}/github.com/gogo/protobuf/gogoproto/gogo.proto)
set(_gapi ${CDEMO_GOCODE}/github.com/grpc-ecosystem/grpc-gateway/third_party/googleapis/google/api)
set(CDEMO_HAVE_ETCD OFF)
set(CDEMO_ETCD_MISSING "")
foreach(what CDEMO_GRPCPP_FOUND CDEMO_PROTOBUF_FOUND CDEMO_PROTOC CDEMO_GRPC_CPP_PLUGIN)
  if(NOT ${what})
    string(APPEND CDEMO_ETCD_MISSING " ${what}")
  endif()
endforeach()
foreach(file ${_etcd_src}/etcdserver/etcdserverpb/rpc.proto ${_etcd_src}/mvcc/mvccpb/kv.proto
    ${_etcd_src}/auth/authpb/auth.proto ${_gogo} ${_gapi}/annotations.proto ${_gapi}/http.proto)
  if(NOT EXISTS ${file})
    string(APPEND CDEMO_ETCD_MISSING " ${file}")
  endif()
endforeach()

if(CDEMO_ETCD_MISSING STREQUAL "")
  set(CDEMO_HAVE_ETCD ON)
  set(_root ${PROJECT_BINARY_DIR}/etcd_proto)
  set(_protos
    "${_etcd_src}/etcdserver/etcdserverpb/rpc.proto=etcd/etcdserver/etcdserverpb/rpc.proto"
    "${_etcd_src}/mvcc/mvccpb/kv.proto=etcd/mvcc/mvccpb/kv.proto"
    "${_etcd_src}/auth/authpb/auth.proto=etcd/auth/authpb/auth.proto"
    "${_gogo}=gogoproto/gogo.proto"
    "${_gapi}/annotations.proto=google/api/annotations.proto"
    "${_gapi}/http.proto=google/api/http.proto")
  set(_sources "")
  foreach(pair ${_protos})
    string(REPLACE "=" ";" parts "${pair}")
    list(GET parts 0 from)
    list(GET parts 1 to)
    get_filename_component(stem ${to} NAME_WE)
    get_filename_component(dir ${to} DIRECTORY)
    set(out_base ${_root}/${dir}/${stem})
    set(outputs ${out_base}.pb.cc ${out_base}.pb.h)
    set(grpc_arg "")
    if(stem STREQUAL "rpc")
      list(APPEND outputs ${out_base}.grpc.pb.cc ${out_base}.grpc.pb.h)
      set(grpc_arg --grpc_out=${_root} --plugin=protoc-gen-grpc=${CDEMO_GRPC_CPP_PLUGIN})
    endif()
    # Copied at configure time, all of them before any compile: each sees its
    # imports under the prefix.
    configure_file(${from} ${_root}/${to} COPYONLY)
    add_custom_command(OUTPUT ${outputs}
      COMMAND ${CDEMO_PROTOC} -I${_root} -I/usr/include --cpp_out=${_root} ${grpc_arg}
        ${_root}/${to}
      DEPENDS ${_root}/${to} ${CDEMO_PROTOC}
      COMMENT "protoc ${to}")
    list(APPEND _sources ${out_base}.pb.cc)
    if(stem STREQUAL "rpc")
      list(APPEND _sources ${out_base}.grpc.pb.cc)
    endif()
  endforeach()
  add_library(cdemo_etcd_proto STATIC ${_sources})
  target_include_directories(cdemo_etcd_proto SYSTEM PUBLIC ${_root})
  target_link_libraries(cdemo_etcd_proto PUBLIC PkgConfig::CDEMO_GRPCPP PkgConfig::CDEMO_PROTOBUF)
  message(STATUS "etcd engine: on (protos from ${CDEMO_GOCODE}, server ${CDEMO_ETCD_SERVER})")
else()
  message(STATUS "etcd engine: off, missing:${CDEMO_ETCD_MISSING} (deploy/install-deps.sh installs them)")
endif()
