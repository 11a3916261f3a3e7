# comanip-can: the host tuning tool (owner: tool work).
