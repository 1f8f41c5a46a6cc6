# Shared by the interface packages built here against ROS 2 Jazzy's PyPI wheels (not used on a
# real Jazzy install, which has nav2_msgs and bond already).
#
# The wheels' exported CMake targets name include directories of the machine that built them
# (under /opt/python); CMake refuses an imported target whose include directory does not exist.
# Drop those that are absent here from every imported target the dependencies bring in.
cmake_minimum_required(VERSION 3.21)

function(aeq_drop_missing_include_dirs)
  get_property(targets DIRECTORY PROPERTY IMPORTED_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
    if(dirs)
      set(kept "")
      foreach(dir IN LISTS dirs)
        if(dir MATCHES "^\\$<" OR EXISTS "${dir}")
          list(APPEND kept "${dir}")
        endif()
      endforeach()
      set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${kept}")
    endif()
  endforeach()
endfunction()

# What rclpy needs, and only that: the C message code, its type supports (Fast DDS and
# introspection), the Python bindings and the type description (the type hash). The C++
# generators of rosidl_default_generators are left out; they would double the build time.
macro(aeq_find_python_generators)
  find_package(rosidl_cmake REQUIRED)
  find_package(rosidl_generator_type_description REQUIRED)
  find_package(rosidl_generator_c REQUIRED)
  find_package(rosidl_typesupport_c REQUIRED)
  find_package(rosidl_typesupport_fastrtps_c REQUIRED)
  find_package(rosidl_typesupport_introspection_c REQUIRED)
  find_package(rosidl_generator_py REQUIRED)
  # Dependencies (std_msgs' exports) bring in the C++ generators too: unregister them.
  list(FILTER AMENT_EXTENSIONS_rosidl_generate_idl_interfaces EXCLUDE REGEX
       "^rosidl_(generator_cpp|typesupport_cpp|typesupport_fastrtps_cpp|typesupport_introspection_cpp):")
endmacro()
