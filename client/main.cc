#include "client/cli.h"

int main(int argc, char** argv) { return tapsim::client::Main(argc, argv); }
