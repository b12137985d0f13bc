# The web page (server/web/) in a real browser: Debian's chromium and chromium-driver driven by
# python3-selenium (scripts/install-deps.sh), against the real gaitoptd on a loopback port.
# Missing programs are not a reason to skip: the test then fails, naming what is missing.
find_program(GAITOPT_CHROMIUM chromium PATHS /usr/bin NO_DEFAULT_PATH)
find_program(GAITOPT_CHROMEDRIVER chromedriver PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME web_page_browser
         COMMAND ${GAITOPT_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/web_page_test.py)
# Screenshots in the build's test-artifacts/ on every run.
set_tests_properties(web_page_browser PROPERTIES TIMEOUT 900 ENVIRONMENT
    "GAITOPTD=$<TARGET_FILE:gaitoptd>;CHROMIUM=${GAITOPT_CHROMIUM};CHROMEDRIVER=${GAITOPT_CHROMEDRIVER};MODELS=${GAITOPT_MODELS_DIR};EXAMPLES=${PROJECT_SOURCE_DIR}/examples;WORKDIR=${CMAKE_CURRENT_BINARY_DIR};ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts;GAITOPT_MODELS_DIR=${GAITOPT_MODELS_DIR}")
