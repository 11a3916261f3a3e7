#pragma once
// The scenario runner's rig choice `--board f405` (docs/virtual-board.md, "comanip-sim run --board
// f405"): a scenario run through the board's own code (board/joint_ctrl_f405/board_io.cpp,
// can_link.cpp, the drivers) on the virtual STM32F405, by F405Rig (f405_rig.hpp), in place of the
// law-level BoardRig. What it cannot run yet is refused by name (the error names it).
#include <memory>
#include <string>

#include "sim_host/runner/scenario_run.hpp"

namespace comanip::sim {

// A RigFactory (scenario_run.hpp). Fault events are injected at the virtual MCU's pins, counters
// and interrupt lines (f405_faults.hpp); with a host_silence event the board's CAN link runs on
// the virtual bxCAN with the modelled host's heartbeats. Refuses a control rate other than the
// board's 10 kHz (TIM8's period is fixed by its bring-up). The board's application runs its own
// AppConfig (board_io.cpp's), not `board`. Every parameter set given to the board, the first
// and each β change's, has the encoders' counter widths of its timers (TIM2/TIM5 32 bits,
// TIM3/TIM4 16, board/joint_ctrl_f405/README.md) whatever the scenario says: they are the
// hardware's. One per process (the board's state is static).
std::unique_ptr<ScenarioRig> make_f405_rig(const Scenario& s, RcmPlant plant, const app::AppConfig& board,
                                           std::string& error);

class F405Rig;
// The board-level rig inside a rig make_f405_rig made (for tests that read the virtual MCU).
F405Rig& f405_rig(ScenarioRig& made);

}  // namespace comanip::sim
