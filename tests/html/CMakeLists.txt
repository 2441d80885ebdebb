# The HTML reports as a user meets them: made by bondlab, opened in headless Chromium (Debian's
# chromium, installed by scripts/setup.sh), checked for script errors and for the elements a reader
# looks for (check_html_report.py). One test per report kind. Without chromium the tests fail and
# say so: a report nobody has rendered is not tested.
if(NOT Python3_Interpreter_FOUND)
  return()
endif()
find_program(BONDLAB_CHROMIUM NAMES chromium chromium-browser google-chrome)
if(NOT BONDLAB_CHROMIUM)
  set(BONDLAB_CHROMIUM chromium)  # the check script fails and names the package
endif()
set(check ${CMAKE_CURRENT_SOURCE_DIR}/check_html_report.py)
set(work ${CMAKE_CURRENT_BINARY_DIR})
if(TARGET bondlab_diagnosis)
  # paper_like_synthetic.csv was drawn with shear softening and restiffening after crushing
  # (data/rod/README.md): the report must show both selected.
  add_test(NAME html_report_diagnose
           COMMAND Python3::Interpreter ${check} --bondlab $<TARGET_FILE:bondlab> --chromium ${BONDLAB_CHROMIUM}
                   --work ${work}/diagnose --expect-effects shear_softening,crush_restiffening
                   diagnose ${PROJECT_SOURCE_DIR}/data/rod/paper_like_synthetic.csv)
  add_test(NAME html_report_diagnose_base_law
           COMMAND Python3::Interpreter ${check} --bondlab $<TARGET_FILE:bondlab> --chromium ${BONDLAB_CHROMIUM}
                   --work ${work}/diagnose_base --expect-effects=
                   diagnose ${PROJECT_SOURCE_DIR}/data/rod/base_law_paper_values.csv)
  set_tests_properties(html_report_diagnose html_report_diagnose_base_law PROPERTIES TIMEOUT 300)
endif()
if(TARGET bondlab_campaign)
  add_test(NAME html_report_campaign
           COMMAND Python3::Interpreter ${check} --bondlab $<TARGET_FILE:bondlab> --chromium ${BONDLAB_CHROMIUM}
                   --work ${work}/campaign campaign ${PROJECT_SOURCE_DIR})
  set_tests_properties(html_report_campaign PROPERTIES TIMEOUT 300)
endif()
if(TARGET bondlab_specimen)
  # A tiny specimen-level fit (100 discs to 1 % strain, two sigma3, two replicate samples, R_tb free,
  # generations 0 and 1: 44 DEM runs) and its page, checked against the fit's own files.
  add_test(NAME html_report_specimen
           COMMAND Python3::Interpreter ${check} --bondlab $<TARGET_FILE:bondlab> --chromium ${BONDLAB_CHROMIUM}
                   --work ${work}/specimen specimen ${PROJECT_SOURCE_DIR})
  # A tiny specimen diagnosis (the same samples, bond rolling hidden and the one candidate, generation
  # 0 of each fit: 36 DEM runs) and its page, checked against its report.json.
  add_test(NAME html_report_specimen_diagnosis
           COMMAND Python3::Interpreter ${check} --bondlab $<TARGET_FILE:bondlab> --chromium ${BONDLAB_CHROMIUM}
                   --work ${work}/specimen_diagnosis specimen-diagnosis ${PROJECT_SOURCE_DIR})
  set_tests_properties(html_report_specimen html_report_specimen_diagnosis PROPERTIES TIMEOUT 300)
endif()
