// A small valid PDF for tests (pages of filled rectangles), shared by the image-format and the
// sam-read page tests.
#pragma once

#include <array>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace sam::test {

// A PDF of the given pages, each a list of filled rectangles (x y w h in points, from the
// bottom-left), page size w x h points. The xref offsets are computed, so the file is valid.
inline std::string pdf_of(double w, double h, const std::vector<std::vector<std::array<int, 4>>>& pages) {
    std::vector<std::string> objects;
    const int n = static_cast<int>(pages.size());
    std::string kids;
    for (int i = 0; i < n; ++i) kids += std::to_string(3 + 2 * i) + " 0 R ";
    objects.push_back("<< /Type /Catalog /Pages 2 0 R >>");
    objects.push_back("<< /Type /Pages /Kids [" + kids + "] /Count " + std::to_string(n) + " >>");
    for (int i = 0; i < n; ++i) {
        std::ostringstream content;
        content << "0 0 0 rg\n";
        for (const auto& r : pages[i]) content << r[0] << ' ' << r[1] << ' ' << r[2] << ' ' << r[3] << " re f\n";
        std::ostringstream page;
        page << "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 " << w << ' ' << h << "] /Contents " << 4 + 2 * i << " 0 R >>";
        objects.push_back(page.str());
        objects.push_back("<< /Length " + std::to_string(content.str().size()) + " >>\nstream\n" + content.str() + "endstream");
    }
    std::string pdf = "%PDF-1.4\n";
    std::vector<std::size_t> offsets;
    for (std::size_t i = 0; i < objects.size(); ++i) {
        offsets.push_back(pdf.size());
        pdf += std::to_string(i + 1) + " 0 obj\n" + objects[i] + "\nendobj\n";
    }
    const std::size_t xref = pdf.size();
    pdf += "xref\n0 " + std::to_string(objects.size() + 1) + "\n0000000000 65535 f \n";
    for (auto off : offsets) {
        char line[24];
        std::snprintf(line, sizeof line, "%010zu 00000 n \n", off);
        pdf += line;
    }
    pdf += "trailer\n<< /Size " + std::to_string(objects.size() + 1) + " /Root 1 0 R >>\nstartxref\n" + std::to_string(xref) + "\n%%EOF\n";
    return pdf;
}

}  // namespace sam::test
