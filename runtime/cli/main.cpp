// The `lantern` program. main() only wires modules: see runtime/app/.
#include <cstdio>

int main(int argc, char** argv) {
    (void)argc;
    (void)argv;
    std::puts("lantern: usage: lantern caps|render|bench");
    return 0;
}
