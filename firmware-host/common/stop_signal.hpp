#pragma once
// How the programs under firmware-host/ stop: SIGINT or SIGTERM raises one flag, which their loops poll and
// then finish as they would at the end of their work (summaries printed, files closed, exit status 0).
namespace grconv::program {

// Installs the SIGINT/SIGTERM handler. Without SA_RESTART: a blocking call the signal interrupts returns
// EINTR, so the loop around it sees the flag at once. `also` (optional) runs in the handler after the flag is
// raised, for a wait the flag alone does not end; it must be async-signal-safe.
void stop_on_signals(void (*also)() = nullptr);

// True once SIGINT or SIGTERM arrived.
bool stop_requested();

}  // namespace grconv::program
