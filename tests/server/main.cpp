// The test runner of tests/server, which is also the server child of the crash test:
//   tava_server_tests --serve-child DB PORT WEB SITES   runs the server (real store, service and HTTP) until
//   killed, after writing "PORT <n>" on stdout once it listens.
#include <gtest/gtest.h>

#include <cstring>
#include <iostream>

#include "harness.hpp"

int main(int argc, char** argv) {
  if (argc == 6 && std::strcmp(argv[1], "--serve-child") == 0) {
    auto store = tava::store::open_sqlite_store(argv[2]);
    tava::server::ServiceOptions options;
    options.admin_token = harness::kAdmin;
    options.enroll_per_minute = 0;  // the load re-enrols from 127.0.0.1 after every kill
    tava::server::Studies service(*store, options);
    service.add(harness::short_study(std::atoi(argv[5])));
    tava::server::HttpServer http(service, {"127.0.0.1", std::atoi(argv[3]), argv[4], 8});
    const int port = http.bind();
    std::cout << "PORT " << port << std::endl;
    http.run();
    return 0;
  }
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
