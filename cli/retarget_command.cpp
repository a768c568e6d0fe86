#include <cstdio>
int run_retarget(int, char**) { std::fprintf(stderr, "retarget: not built yet\n"); return 2; }
