# Generates both vendors' types from qvsim.idl into the build tree (docs/dds.md):
#   qvsim_idl_fastdds  fastddsgen -cs (the member `header` differs from type Header only by case;
#                      without -cs fastddsgen fails). No -typeobject: Cyclone 0.10 rejects Fast
#                      readers that announce type information, and a recorder stores raw CDR.
#   qvsim_idl_cyclone  idlc with the extensibility written out (final), the C binding (Debian 12
#                      ships no Cyclone C++ binding).
# Only libs/bus/<backend> links these.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CycloneDDS REQUIRED)
find_program(QVSIM_FASTDDSGEN fastddsgen REQUIRED)
enable_language(C)  # idlc emits C

set(qvsim_idl ${CMAKE_CURRENT_SOURCE_DIR}/qvsim.idl)

set(fast_dir ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
set(fast_sources ${fast_dir}/qvsim.cxx ${fast_dir}/qvsimPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${fast_sources} ${fast_dir}/qvsim.h ${fast_dir}/qvsimPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fast_dir}
  COMMAND ${QVSIM_FASTDDSGEN} -cs -replace -d ${fast_dir} ${qvsim_idl}
  DEPENDS ${qvsim_idl}
  COMMENT "fastddsgen -cs qvsim.idl"
  VERBATIM)
add_library(qvsim_idl_fastdds STATIC ${fast_sources})
target_include_directories(qvsim_idl_fastdds PUBLIC ${fast_dir})
target_link_libraries(qvsim_idl_fastdds PUBLIC fastrtps fastcdr)

idlc_generate(TARGET qvsim_idl_cyclone_sources FILES ${qvsim_idl} DEFAULT_EXTENSIBILITY final)
add_library(qvsim_idl_cyclone STATIC)
target_link_libraries(qvsim_idl_cyclone PRIVATE qvsim_idl_cyclone_sources PUBLIC CycloneDDS::ddsc)
target_include_directories(qvsim_idl_cyclone PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
