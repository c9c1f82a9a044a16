// Both sides of the typed request/reply, for a file that is client of one
// rpc and server of another. Include dds/rpc_client.h or dds/rpc_server.h
// when one side is all a file uses.
#pragma once

#include "dds/rpc_client.h"
#include "dds/rpc_server.h"
