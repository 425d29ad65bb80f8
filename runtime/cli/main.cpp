// The `lantern` program. main() only wires modules: the commands live in runtime/app/.
#include "app/Commands.h"

int main(int argc, char** argv) {
    lantern::app::tuneMallocForSoftwareVulkan();
    return lantern::app::runCli(argc, argv);
}
