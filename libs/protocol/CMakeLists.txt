# The participant protocol as data (protocol.hpp, header only, constexpr): steps, endpoints, transitions, answer
# kinds, recruitment keys and error codes. The server, the load tester and, through GET /api/state, the pages
# take them from here.
add_library(tava_protocol INTERFACE)
add_library(tava::protocol ALIAS tava_protocol)
target_include_directories(tava_protocol INTERFACE include)
target_compile_features(tava_protocol INTERFACE cxx_std_20)
