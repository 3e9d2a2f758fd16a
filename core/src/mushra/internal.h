// What the MUSHRA sources share and nobody else needs: the checks every rating passes, whatever
// format it came in (ratings.cpp: CSV; hemvip.cpp: HEMVIP's JSON export).
#pragma once
#include <string>

#include "headmotion/mushra.h"

namespace headmotion::mushra::detail {

// A finite number, surrounding blanks allowed; false for anything else (empty included).
bool parseNumber(const std::string& text, double& value);

// The score of `text` (a number in 0-100); InputError "<file>:<place>: <field> ..." otherwise.
double checkedScore(const std::string& text, const std::string& file, const std::string& place, const std::string& field = "rating_score");

// Resolves the stimulus of `r` against the manifest: "reference" (webMUSHRA's name for the
// hidden reference) becomes the hidden reference of r.trialId; then the id must be in the
// manifest and belong to r.trialId. InputError at stimulusPlace / trialPlace otherwise.
void checkStimulus(Rating& r, const Manifest& manifest, const std::string& stimulusPlace, const std::string& trialPlace);

}  // namespace headmotion::mushra::detail
