// herd_attacker: the attacker's process.
#include "agents/nodes/herd_agent_main.h"

int main(int argc, char** argv) { return herding::agents::agentMain(argc, argv, "herd_attacker", "attacker"); }
