/* main.c - entry point of build/crusher; everything lives in cli.c. */
#include "cli.h"

int main(int argc, char **argv) { return ct_main(argc, argv); }
