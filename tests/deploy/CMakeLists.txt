# deploy.nginx: docs/deploy.md on loopback — Debian's nginx as the TLS-terminating reverse proxy of
# docs/deploy/nginx.conf in front of tava serve (trusted and untrusted proxy, the event stream, a load through it,
# tava serve's own HTTPS). Exit 77 (skipped) when nginx or openssl is missing.
add_test(NAME deploy.nginx COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/nginx_test.sh $<TARGET_FILE:tava>)
set_tests_properties(deploy.nginx PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS deploy RUN_SERIAL TRUE)

# deploy.restore: tava restore after a kill -9 of the server (tests/deploy/restore_test.sh); the admin token of
# --admin-token-file never printed.
add_test(NAME deploy.restore COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/restore_test.sh $<TARGET_FILE:tava> /usr/bin/python3)
set_tests_properties(deploy.restore PROPERTIES TIMEOUT 120 LABELS deploy)

# deploy.guide: docs/deploy.md executed (tests/deploy/guide_test.sh): the Debian package built, installed, the
# service behind nginx with HTTPS, a backup and a restore. As root, and only in CI or with TAVA_SYSTEM_TESTS=1
# (it installs the package and starts nginx on ports 80 and 443): skipped (exit 77) otherwise.
add_test(NAME deploy.guide COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/guide_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(deploy.guide PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS deploy RUN_SERIAL TRUE)
