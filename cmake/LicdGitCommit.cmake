# Writes OUTPUT (git_commit.cpp) with the commit of SOURCE_DIR, only when it changed, so that
# an unchanged commit recompiles nothing. Run at build time by core/version (cmake -P).
#   -DSOURCE_DIR=...  -DOUTPUT=...  -DFALLBACK=<commit when SOURCE_DIR is no git checkout>
set(commit "")
find_program(GIT git)
if(GIT AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND ${GIT} -C ${SOURCE_DIR} rev-parse --short=12 HEAD
                  RESULT_VARIABLE rc OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(rc EQUAL 0)
    # Tracked files changed since the commit: say so (untracked files, e.g. build/, do not count).
    execute_process(COMMAND ${GIT} -C ${SOURCE_DIR} status --porcelain --untracked-files=no
                    RESULT_VARIABLE rc OUTPUT_VARIABLE changes ERROR_QUIET)
    if(rc EQUAL 0 AND NOT changes STREQUAL "")
      string(APPEND commit "-dirty")
    endif()
  else()
    set(commit "")
  endif()
endif()
if(commit STREQUAL "")
  set(commit "${FALLBACK}")
endif()
if(commit STREQUAL "")
  set(commit "unknown")
endif()
set(content "// Generated at build time by cmake/LicdGitCommit.cmake.\nnamespace licd::build {\nextern const char kGitCommit[] = \"${commit}\";\n}  // namespace licd::build\n")
set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL content)
  file(WRITE "${OUTPUT}" "${content}")
endif()
