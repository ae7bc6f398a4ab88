# deploy.nginx: docs/deploy.md on loopback — Debian's nginx as the TLS-terminating reverse proxy of
# docs/deploy/nginx.conf in front of tava serve (trusted and untrusted proxy, the event stream, a load through it,
# tava serve's own HTTPS). Exit 77 (skipped) when nginx or openssl is missing.
add_test(NAME deploy.nginx COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/nginx_test.sh $<TARGET_FILE:tava>)
set_tests_properties(deploy.nginx PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS deploy RUN_SERIAL TRUE)
