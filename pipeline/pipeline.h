// The stages joined: see the functions below.
#pragma once
