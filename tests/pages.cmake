# The teaching pages against their sources (tests/test_pages.py): the code blocks equal the
# technique files between their markers, every image link resolves and every generated image is
# shown, every heatmap has its legend, the static figure blocks regenerate byte for byte
# (scripts/figures.py --check: no sample runs, about a second), the words before "## Study".
find_program(AA_PYTHON3 NAMES python3 HINTS /usr/bin REQUIRED)
add_test(NAME pages
         COMMAND ${AA_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/test_pages.py
                 --source ${PROJECT_SOURCE_DIR})
set_tests_properties(pages PROPERTIES LABELS "pages")
