// The shadow map needs depth only: no colour output.
void main() {}
