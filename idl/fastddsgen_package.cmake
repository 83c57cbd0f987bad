# cmake -P script: generates one package's IDL types with fastddsgen.
# In: FASTDDSGEN, IDL_ROOT, PKG, KIND (msg|srv), TYPES (list), OUT_ROOT.
# fastddsgen writes every file flat and re-emits included types, so it runs into a scratch folder
# and only the files of this package's types are kept, in OUT_ROOT/<pkg>/<kind>/. The generated
# deserializers only catch NotEnoughMemoryException; they are widened to catch every Fast CDR
# exception so that one malformed sample cannot abort a subscriber.
set(scratch ${OUT_ROOT}/_scratch/${PKG}/${KIND})
# fastddsgen preprocesses into its temporary folder under each IDL's own file name: packages
# generated in parallel with same-named types (geometry_msgs and vision_msgs Pose2D) need their
# own temporary folder.
set(temp ${OUT_ROOT}/_tmp/${PKG}/${KIND})
file(REMOVE_RECURSE ${scratch} ${temp})
file(MAKE_DIRECTORY ${scratch} ${temp} ${OUT_ROOT}/${PKG}/${KIND})
set(files)
foreach(type IN LISTS TYPES)
  list(APPEND files ${IDL_ROOT}/${PKG}/${KIND}/${type}.idl)
endforeach()
execute_process(
  COMMAND ${FASTDDSGEN} -cs -replace -t ${temp} -I ${IDL_ROOT} -d ${scratch} ${files}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR err MATCHES "error")
  message(FATAL_ERROR "fastddsgen failed for ${PKG}/${KIND}:\n${out}\n${err}")
endif()
foreach(type IN LISTS TYPES)
  foreach(suffix .h .cxx PubSubTypes.h PubSubTypes.cxx)
    set(src ${scratch}/${type}${suffix})
    if(NOT EXISTS ${src})
      message(FATAL_ERROR "fastddsgen did not produce ${type}${suffix} for ${PKG}/${KIND}")
    endif()
    file(READ ${src} text)
    if(suffix STREQUAL "PubSubTypes.cxx")
      string(REPLACE "catch (eprosima::fastcdr::exception::NotEnoughMemoryException& /*exception*/)"
                     "catch (eprosima::fastcdr::exception::Exception& /*exception*/)" text "${text}")
      if(text MATCHES "NotEnoughMemoryException&")
        message(FATAL_ERROR "${type}PubSubTypes.cxx: could not widen the deserializer's catch")
      endif()
    endif()
    file(WRITE ${OUT_ROOT}/${PKG}/${KIND}/${type}${suffix} "${text}")
  endforeach()
endforeach()
file(REMOVE_RECURSE ${scratch} ${temp})
