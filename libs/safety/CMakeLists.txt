add_library(amdtdc_safety
  src/modes.cpp
  src/actuator_guard.cpp
  src/measurement_monitor.cpp
  src/alarms.cpp
  src/supervisor_machine.cpp)
add_library(amdtdc::safety ALIAS amdtdc_safety)
target_include_directories(amdtdc_safety PUBLIC include)

amdtdc_add_test(NAME safety_test LABEL unit
  SOURCES tests/modes_test.cpp tests/actuator_guard_test.cpp tests/measurement_monitor_test.cpp
    tests/alarms_test.cpp tests/supervisor_machine_test.cpp
  LIBS amdtdc::safety amdtdc::alloc_counter)
